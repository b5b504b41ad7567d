//! Bad input: each gets one clear line on standard error, exit status 2, no
//! panic, and no output file left behind.

use crate::common;

use common::{TempDir, run_in};

/// [`common::rejects`] with one expected message.
fn rejects(test: &str, files: &[(&str, &str)], args: &[&str], message: &str) {
    common::rejects(test, files, args, &[message]);
}

fn rejects_obj(test: &str, obj: &str, message: &str) {
    rejects(test, &[("m.obj", obj)], &["--mesh", "m.obj"], message);
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn missing_file() {
    rejects(
        "missing",
        &[],
        &["--mesh", "nothing.obj"],
        "cannot read nothing.obj",
    );
    rejects("unknown", &[], &["--mesh", "cube"], "unknown mesh 'cube'");
}

#[test]
fn malformed_or_empty_obj() {
    rejects_obj(
        "malformed",
        "v 0 0 zero\nf 1 2 3\n",
        "malformed vertex position",
    );
    rejects_obj(
        "badface",
        &format!("{TRIANGLE}f 1 two 3\n"),
        "malformed face",
    );
    rejects_obj("empty", "", "no faces");
    rejects_obj("nofaces", TRIANGLE, "no faces");
    rejects_obj("comments", "# nothing here\n", "no faces");
}

#[test]
fn out_of_range_indices() {
    rejects_obj(
        "index",
        &format!("{TRIANGLE}f 1 2 4\n"),
        "refers to a vertex that does not exist",
    );
    rejects_obj(
        "normal",
        &format!("{TRIANGLE}vn 0 0 1\nf 1//1 2//1 3//2\n"),
        "refers to a normal that does not exist",
    );
}

#[test]
fn non_finite_coordinates_and_normals() {
    rejects_obj(
        "nan",
        "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "non-finite coordinate",
    );
    rejects_obj(
        "inf",
        "v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n",
        "vertex 2 has a non-finite",
    );
    rejects_obj(
        "zeronormal",
        &format!("{TRIANGLE}vn 0 0 0\nf 1//1 2//1 3//1\n"),
        "normal 1 is zero or not finite",
    );
}

#[test]
fn zero_size_mesh() {
    rejects_obj("zero", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n", "zero size");
}

#[test]
fn bad_option_values() {
    let cases: &[(&[&str], &str)] = &[
        (&["--size", "0x10"], "invalid value '0x10' for '--size"),
        (&["--size", "big"], "expected WxH"),
        (
            &["--mode", "phong"],
            "expected one of blinn, lambert, cutoff, adaptive, paper",
        ),
        (&["--format", "rgb666"], "invalid value 'rgb666'"),
        (&["--frames", "0"], "invalid value '0' for '--frames"),
        (&["--band", "0"], "invalid value '0' for '--band"),
        (&["--scale", "17"], "invalid value '17' for '--scale"),
        (
            &["--shininess", "5000"],
            "shininess must be within 1..=2048",
        ),
        (&["--shininess", "0"], "shininess must be within 1..=2048"),
        (&["--ks", "-1"], "ka, kd and ks must be within 0..=16"),
        (&["--ka", "nan"], "expected a finite number"),
        (
            &["--color", "2,0,0"],
            "colour channels must be within 0..=1",
        ),
        (&["--color", "1,0"], "expected three finite numbers"),
        (
            &["--light", "0,0,0"],
            "direction must be finite and non-zero",
        ),
        (
            &["--light-intensity", "100"],
            "intensity must be within 0..=16",
        ),
        (
            &[
                "--light", "1,0,0", "--light", "0,1,0", "--light", "0,0,1", "--light", "1,1,1",
                "--light", "-1,0,0",
            ],
            "5 lights given with --light; at most 4",
        ),
        (&["--distance", "1"], "--distance 1 is out of range"),
        (&["--yaw", "inf"], "expected a finite number"),
        (&["--mesh", "sphere:2x1"], "invalid shape"),
        (&["--mesh", "torus:big"], "bad resolution 'big' for torus"),
        (
            &["--no-such-option"],
            "unexpected argument '--no-such-option'",
        ),
    ];
    for (k, (args, message)) in cases.iter().enumerate() {
        rejects(&format!("option{k}"), &[], args, message);
    }
}

#[test]
fn unwritable_output() {
    let dir = TempDir::new("unwritable");
    let out = run_in(
        dir.path(),
        &["--size", "16x16", "--out", "no/such/dir/x.png"],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot write no/such/dir/x.png"), "{err}");
    assert!(dir.files().is_empty());
}

#[test]
fn window_without_the_feature() {
    if cfg!(feature = "window") {
        println!("skipped: built with the window feature");
        return;
    }
    let dir = TempDir::new("window");
    let out = run_in(dir.path(), &["--window"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--window needs the `window` feature"), "{err}");
    assert!(dir.files().is_empty());
}

#[test]
fn convert_rejects_bad_input_too() {
    let dir = TempDir::new("convert");
    std::fs::write(dir.join("m.obj"), "v nan 0 0\n").unwrap();
    for input in ["m.obj", "missing.obj"] {
        let out = run_in(dir.path(), &["convert", input, "--out", "m.rs"]);
        assert_eq!(out.status.code(), Some(2));
        assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
        assert!(!dir.join("m.rs").exists());
    }
}
