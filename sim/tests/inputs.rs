//! The simulator never hangs and never misleads on its inputs: special and
//! huge files, sizes checked before allocation, complete error lines, clear
//! messages for odd OBJ files, material lines, mixed normals and `convert`
//! with a hostile file name (issue 10, items 6 to 11).

use crate::common;

use std::fs;

use common::{TempDir, assert_refused, int, make_special, run_in, run_limited, stats};

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

/// `--mesh` with `mesh` plus a small render, under the time and memory
/// limits of [`run_limited`].
fn render(dir: &std::path::Path, mesh: &str) -> std::process::Output {
    run_limited(
        dir,
        &["--mesh", mesh, "--size", "24x24", "--out", "o.png"],
        60,
    )
    .unwrap_or_else(|| panic!("--mesh {mesh} hangs"))
}

#[test]
fn only_regular_files_are_read_and_never_block() {
    let dir = TempDir::new("special-inputs");
    let out = render(dir.path(), "/dev/zero");
    assert_refused(&out, "/dev/zero", "not a regular file");
    fs::create_dir(dir.join("meshes")).unwrap();
    let out = render(dir.path(), "meshes");
    assert_refused(&out, "a directory", "cannot read meshes: it is a directory");
    let mut material_files = vec!["/dev/zero"];
    if make_special(dir.path(), "mkfifo", &["fifo.obj"]) {
        let out = render(dir.path(), "fifo.obj");
        assert_refused(&out, "a FIFO", "not a regular file");
        material_files.push("fifo.obj");
    }
    // A material file that is not a regular file is never opened: a
    // warning, and the demo material.
    for mtl in material_files {
        fs::write(dir.join("m.obj"), format!("mtllib {mtl}\n{TRIANGLE}")).unwrap();
        let out = render(dir.path(), "m.obj");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "mtllib {mtl}: {err}");
        assert!(err.contains("not a regular file"), "mtllib {mtl}: {err}");
    }
    assert!(!dir.path().join("m.obj.tmp").exists());
}

#[test]
fn a_file_past_the_size_limit_is_refused_before_it_is_parsed() {
    let dir = TempDir::new("huge-input");
    // Sparse: no disk space used.
    let f = fs::File::create(dir.join("huge.obj")).unwrap();
    f.set_len(glisten_sim::meshes::MAX_OBJ_BYTES + 1).unwrap();
    let out = render(dir.path(), "huge.obj");
    assert_refused(
        &out,
        "huge",
        "larger than 256 MiB, the largest OBJ file read",
    );
    let out = run_limited(dir.path(), &["convert", "huge.obj"], 60).unwrap();
    assert_refused(&out, "convert huge", "larger than 256 MiB");
}

#[test]
fn built_in_sizes_are_checked_before_allocating() {
    let dir = TempDir::new("alloc");
    for spec in ["teapot:10000", "teapot:8000", "teapot:46"] {
        let out = render(dir.path(), spec);
        assert_refused(&out, spec, "teapot subdivisions must be 2..=45");
    }
    for spec in ["sphere:60000x60000", "icosphere:60000", "torus:60000x60000"] {
        let out = render(dir.path(), spec);
        assert_refused(&out, spec, spec);
    }
    assert!(dir.files().is_empty());
}

#[test]
fn usage_errors_are_one_complete_line() {
    let dir = TempDir::new("usage");
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["convert"],
            &["required arguments were not provided", "<FILE.obj>"],
        ),
        (
            &["--window", "--out", "x.png", "--compare"],
            &["'--window' cannot be used with", "--out", "--compare"],
        ),
        (&["--size", "-1x5"], &["'-1x5' for '--size", "expected WxH"]),
        (
            &["--shininess", "-1"],
            &["'-1' for '--shininess", "1..=2048"],
        ),
        (
            &["--band", "-1"],
            &["'-1' for '--band", "whole number of rows"],
        ),
        (&["--scale", "-1"], &["'-1' for '--scale", "1..=16"]),
        (&["--frames", "-1"], &["'-1' for '--frames", "at least 1"]),
        (&["--frames", "0"], &["'0' for '--frames", "at least 1"]),
        (
            &["--pitch", "-inf"],
            &["'-inf' for '--pitch", "finite number"],
        ),
        (&["--yaw", "-inf"], &["'-inf' for '--yaw", "finite number"]),
        (
            &["--format", "rgb666"],
            &["'rgb666' for '--format", "rgb565", "rgb888"],
        ),
    ];
    for (args, parts) in cases {
        let out = run_in(dir.path(), args);
        assert_refused(&out, &format!("{args:?}"), parts[0]);
        let err = String::from_utf8_lossy(&out.stderr);
        for part in *parts {
            assert!(err.contains(part), "{args:?}: expected '{part}' in: {err}");
        }
    }
    // Negative angles parse.
    let s = stats(
        dir.path(),
        &[
            "--mesh",
            "sphere:12x6",
            "--size",
            "16x16",
            "--pitch",
            "-30",
            "--yaw",
            "-45.5",
        ],
    );
    assert!(int(&s, "pixels_shaded") > 0);
}

fn load(dir: &std::path::Path, obj: &str) -> std::process::Output {
    fs::write(dir.join("m.obj"), obj).unwrap();
    render(dir, "m.obj")
}

#[test]
fn odd_obj_files_get_accurate_messages() {
    let dir = TempDir::new("messages");
    let mut bad = b"v 0 0 0\nv 1 \xff 0\n".to_vec();
    bad.extend_from_slice(b"v 0 1 0\nf 1 2 3\n");
    fs::write(dir.join("m.obj"), &bad).unwrap();
    let out = render(dir.path(), "m.obj");
    assert_refused(
        &out,
        "invalid UTF-8",
        "m.obj: line 2, column 5: invalid UTF-8 (byte 0xFF)",
    );
    // Tiny and huge meshes have a size: they are fitted.
    for scale in ["1e-170", "1e160", "1e-290"] {
        let obj = format!("v 0 0 0\nv {scale} 0 0\nv 0 {scale} 0\nf 1 2 3\n");
        let out = load(dir.path(), &obj);
        assert!(
            out.status.success(),
            "{scale}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out = load(dir.path(), "v 0 0 0\nv 1e-310 0 0\nv 0 1e-310 0\nf 1 2 3\n");
    assert_refused(
        &out,
        "subnormal",
        "only 1e-310 across, below the smallest size",
    );
    let out = load(dir.path(), "v 0 0 0\nv 1e305 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_refused(
        &out,
        "beyond the limit",
        "vertex 2 has the coordinate 1e305, beyond the limit of +-1e300",
    );
}

#[test]
fn relative_indices_out_of_range_are_refused_without_overflow() {
    // Found by `glisten-fuzz obj`: tobj computed the index with an overflow.
    let dir = TempDir::new("relative");
    let cases = [
        (
            "vn 0 0 1\nf 1//1 2//1 3//-12\n",
            "line 5: a face refers to normal -12, but only 1 come before it",
        ),
        (
            "f 1 2 -4\n",
            "line 4: a face refers to vertex -4, but only 3 come before it",
        ),
        (
            "vt 0 0\nf 1/-2 2/1 3/1\n",
            "refers to texture coordinate -2",
        ),
        ("f 1 0 2\n", "the vertex index 0"),
    ];
    for (tail, message) in cases {
        let out = load(dir.path(), &format!("v 0 0 0\nv 1 0 0\nv 0 1 0\n{tail}"));
        assert_refused(&out, tail, message);
    }
    let out = load(dir.path(), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
    assert!(out.status.success(), "{out:?}");
}

#[test]
fn material_lines_warn_and_mixed_normals_are_refused() {
    let dir = TempDir::new("materials");
    // Materials are read (issue 9, item 4): an unusable material line is a
    // warning, never an error.
    let cases = [
        (
            "usemtl",
            "warning: line 1: 'usemtl' without a material name, ignored",
        ),
        (
            "usemtl   ",
            "warning: line 1: 'usemtl' without a material name, ignored",
        ),
        (
            "usemtl\tred",
            "warning: line 1: 'usemtl red' names no material of the MTL files read before it",
        ),
        (
            "mtllib",
            "warning: line 1: 'mtllib' without an MTL file name, ignored",
        ),
        (
            "mtllib\tnone.mtl",
            "warning: line 1: mtllib: cannot read none.mtl",
        ),
    ];
    for (line, warning) in cases {
        let out = load(dir.path(), &format!("{line}\n{TRIANGLE}"));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{line:?}: {err}");
        assert!(err.contains(warning), "{line:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{line:?}: {err}");
    }
    let mixed = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\n\
                 f 1//1 2//1 3//1\nf 2 4 3\n";
    let out = load(dir.path(), mixed);
    assert_refused(
        &out,
        "mixed normals",
        "some faces give vertex normals (line 6) and some do not (line 7)",
    );
    let out = run_in(dir.path(), &["convert", "m.obj"]);
    assert_refused(
        &out,
        "convert mixed normals",
        "some faces give vertex normals",
    );
}

#[test]
fn convert_escapes_the_file_name() {
    let dir = TempDir::new("convert-name");
    let name = "evil\npub fn injected() {}\n.obj";
    fs::write(dir.join(name), TRIANGLE).unwrap();
    let out = run_in(dir.path(), &["convert", name]);
    assert!(out.status.success(), "{out:?}");
    let source = String::from_utf8(out.stdout).unwrap();
    assert!(
        !source
            .lines()
            .any(|l| l.trim_start().starts_with("pub fn injected")),
        "{source}"
    );
    let header = source.lines().next().unwrap();
    assert!(
        header.contains(r#""evil\npub fn injected() {}\n.obj""#),
        "{header}"
    );
}

#[test]
fn materials_from_a_written_mtl_file_warn_and_render() {
    let dir = TempDir::new("mtl-files");
    // Two triangles side by side, one material each; Ns beyond the range.
    fs::write(
        dir.join("two.mtl"),
        "newmtl red\nKd 1 0 0\nNs 5000\nnewmtl green\nKd 0 1 0\nNs 16\n",
    )
    .unwrap();
    let obj = "mtllib two.mtl\nv -1 0 0\nv 0 0 0\nv -1 1 0\nv 0.1 0 0\nv 1 0 0\nv 0.1 1 0\n\
               usemtl red\nf 1 2 3\nusemtl green\nf 4 5 6\n";
    let out = load(dir.path(), obj);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(
        err.trim(),
        "warning: two.mtl: material 'red': Ns 5000 clamped to 1..=2048"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("2 materials"));
    let out = run_in(
        dir.path(),
        &["--mesh", "m.obj", "--ks", "0.1", "--out", "o.png"],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: --ks set the demo material only"),
        "{err}"
    );
    let out = run_in(dir.path(), &["convert", "m.obj"]);
    assert!(out.status.success());
    let source = String::from_utf8_lossy(&out.stdout);
    assert!(source.contains("pub const MATERIALS: [glisten::setup::Material; 2]"));
    assert!(source.contains("Material::new([1.0, 0.0, 0.0], 0.12, 1.0, 0.6, 2048)"));
    assert!(source.contains("pub const RANGES: [(u32, u32); 2] = [\n    (0, 1),\n    (1, 2),\n];"));

    // More ranges than a frame renders objects: a clear error, exit 2.
    let mut mtl = String::new();
    let mut obj = String::from("mtllib many.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    for k in 0..9 {
        mtl.push_str(&format!("newmtl m{k}\nKd 0.5 0.5 0.5\n"));
        obj.push_str(&format!("usemtl m{k}\nf 1 2 3\n"));
    }
    fs::write(dir.join("many.mtl"), mtl).unwrap();
    let out = load(dir.path(), &obj);
    assert_refused(
        &out,
        "nine materials",
        "m.obj: the faces use 9 materials; at most 8 are rendered in one frame",
    );
    let out = run_in(dir.path(), &["convert", "m.obj"]);
    assert_refused(&out, "convert nine", "the faces use 9 materials");
}
