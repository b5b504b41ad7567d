//! The simulator never harms a file: special files, symbolic links, outputs
//! that alias each other or an input, failures after a first output,
//! interrupted runs and long names (issue 10, items 1 to 5).

use crate::common;

use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};

use common::{TempDir, assert_refused, make_special, run_in, run_limited};

const SMALL: [&str; 4] = ["--mesh", "sphere:12x6", "--size", "16x16"];

fn with_small<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut all = SMALL.to_vec();
    all.extend_from_slice(args);
    all
}

#[cfg(unix)]
fn file_type(path: &Path) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = fs::symlink_metadata(path).unwrap().file_type();
    if t.is_fifo() {
        "fifo"
    } else if t.is_char_device() {
        "char device"
    } else if t.is_symlink() {
        "symlink"
    } else if t.is_dir() {
        "dir"
    } else if t.is_file() {
        "file"
    } else {
        "other"
    }
}

#[cfg(unix)]
#[test]
fn special_files_are_refused_before_rendering() {
    let dir = TempDir::new("special");
    // Each kind of file twice: as the JSON and as the PNG destination.
    let mut kinds = Vec::new();
    for ext in ["json", "png"] {
        fs::create_dir(dir.join(&format!("dir.{ext}"))).unwrap();
    }
    kinds.push(("dir", "dir", "it is a directory"));
    if ["json", "png"]
        .iter()
        .all(|ext| make_special(dir.path(), "mkfifo", &[&format!("fifo.{ext}")]))
    {
        kinds.push(("fifo", "fifo", "it is a FIFO"));
    }
    // Copies of /dev/full: writing to one fails with "no space left".
    if ["json", "png"].iter().all(|ext| {
        make_special(
            dir.path(),
            "mknod",
            &[&format!("full.{ext}"), "c", "1", "7"],
        )
    }) {
        kinds.push(("full", "char device", "it is a character device"));
    }
    for (stem, kind, message) in kinds {
        for (option, ext) in [("--stats-json", "json"), ("--out", "png")] {
            let target = format!("{stem}.{ext}");
            let mut args = vec![option, target.as_str()];
            if option == "--stats-json" {
                args.extend(["--out", "a.png"]);
            }
            let out = run_limited(dir.path(), &with_small(&args), 60).expect("no hang");
            assert_refused(&out, &format!("{option} {target}"), message);
            assert_eq!(
                file_type(&dir.join(&target)),
                kind,
                "{target} is left as it was"
            );
            assert!(!dir.join("a.png").exists(), "nothing rendered or written");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(&format!("cannot write {target}")), "{err}");
        }
    }
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_has_its_target_written() {
    let dir = TempDir::new("symlink");
    fs::write(dir.join("real.png"), "old").unwrap();
    std::os::unix::fs::symlink("real.png", dir.join("link.png")).unwrap();
    let out = run_in(dir.path(), &with_small(&["--out", "link.png"]));
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        file_type(&dir.join("link.png")),
        "symlink",
        "the link stays"
    );
    let bytes = fs::read(dir.join("real.png")).unwrap();
    assert!(bytes.starts_with(b"\x89PNG"), "the target is the new PNG");
    assert_eq!(dir.files(), ["link.png", "real.png"]);
    // A link to nothing is refused.
    std::os::unix::fs::symlink("missing.png", dir.join("dangling.png")).unwrap();
    let out = run_in(dir.path(), &with_small(&["--out", "dangling.png"]));
    assert_refused(
        &out,
        "dangling link",
        "symbolic link to a file that does not exist",
    );
    assert!(!dir.join("missing.png").exists());
}

#[test]
fn a_later_failure_leaves_no_earlier_output() {
    let dir = TempDir::new("later");
    let out = run_in(
        dir.path(),
        &with_small(&["--out", "a.png", "--stats-json", "no/such/dir/x.json"]),
    );
    assert_refused(&out, "missing directory", "cannot write no/such/dir/x.json");
    let out = run_in(
        dir.path(),
        &with_small(&[
            "--compare",
            "--out",
            "a.png",
            "--stats-json",
            "no/such/dir/x.json",
        ]),
    );
    assert_refused(
        &out,
        "missing directory with --compare",
        "no such directory",
    );
    assert!(dir.files().is_empty(), "{:?}", dir.files());
    // A directory where the diff image would go.
    fs::create_dir(dir.join("x.diff.png")).unwrap();
    fs::write(dir.join("x.png"), "old").unwrap();
    let out = run_in(
        dir.path(),
        &with_small(&["--compare", "--out", "x.png", "--stats-json", "s.json"]),
    );
    assert_refused(&out, "diff image on a directory", "cannot write x.diff.png");
    assert_eq!(fs::read_to_string(dir.join("x.png")).unwrap(), "old");
    assert_eq!(dir.files(), ["x.diff.png", "x.png"]);
}

#[test]
fn outputs_that_alias_each_other_or_an_input_are_refused() {
    let dir = TempDir::new("alias");
    fs::write(dir.join("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    fs::write(dir.join("f.png"), "old").unwrap();
    let mesh = fs::read(dir.join("m.obj")).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink("f.png", dir.join("l.json")).unwrap();
    let cases: &[&[&str]] = &[
        &["--out", "f.png", "--stats-json", "f.png"],
        &["--out", "f.png", "--stats-json", "./f.png"],
        &["--compare", "--out", "f.png", "--stats-json", "f.diff.png"],
        #[cfg(unix)]
        &["--out", "f.png", "--stats-json", "l.json"],
    ];
    for args in cases {
        let out = run_in(dir.path(), &with_small(args));
        assert_refused(&out, &format!("{args:?}"), "are the same file");
        assert_eq!(fs::read_to_string(dir.join("f.png")).unwrap(), "old");
    }
    let out = run_in(
        dir.path(),
        &[
            "--mesh",
            "m.obj",
            "--size",
            "16x16",
            "--out",
            "o.png",
            "--stats-json",
            "m.obj",
        ],
    );
    assert_refused(
        &out,
        "--stats-json on the mesh",
        "it is the input file m.obj",
    );
    let out = run_in(dir.path(), &["convert", "m.obj", "--out", "./m.obj"]);
    assert_refused(&out, "convert over its input", "it is the input file m.obj");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("m.obj", dir.join("link.rs")).unwrap();
        let out = run_in(dir.path(), &["convert", "m.obj", "--out", "link.rs"]);
        assert_refused(&out, "convert over a link to its input", "input file");
    }
    assert_eq!(
        fs::read(dir.join("m.obj")).unwrap(),
        mesh,
        "the mesh is intact"
    );
    let mut files = dir.files();
    files.retain(|f| f != "link.rs" && f != "l.json");
    assert_eq!(files, ["f.png", "m.obj"]);
}

/// Starts a big render, waits until its PNG is being written into a
/// temporary file, and sends `signal`; returns whether the temporary file
/// was seen in time.
#[cfg(unix)]
fn interrupt_while_writing(dir: &Path, signal: &str) -> bool {
    let mut child = std::process::Command::new(common::BIN)
        .args([
            "--mesh",
            "sphere:12x6",
            "--size",
            "2046x2046",
            "--scale",
            "6",
            "--out",
            "big.png",
        ])
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut seen = false;
    while Instant::now() < deadline {
        let writing = fs::read_dir(dir).unwrap().any(|e| {
            let e = e.unwrap();
            e.file_name().to_string_lossy().ends_with(".tmp")
                && e.metadata().is_ok_and(|m| m.len() > 0)
        });
        if writing {
            seen = true;
            let _ = std::process::Command::new("kill")
                .args([signal, &child.id().to_string()])
                .status();
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        // Not a busy loop: polling flat out took a core from the render
        // and the write it waits for (most of this test's CPU time).
        std::thread::sleep(Duration::from_millis(2));
    }
    let status = child.wait().unwrap();
    if seen {
        // 128 + the signal number: SIGINT 2, SIGTERM 15.
        let code = if signal == "-INT" { 130 } else { 143 };
        assert!(
            status.code() == Some(code) || status.success(),
            "{signal}: {status:?}"
        );
    }
    seen
}

#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_no_temporary_file() {
    let dir = TempDir::new("interrupt");
    let mut caught = 0;
    for signal in ["-TERM", "-INT", "-TERM", "-INT"] {
        if interrupt_while_writing(dir.path(), signal) {
            caught += 1;
        }
        let files = dir.files();
        assert!(
            files.iter().all(|f| !f.ends_with(".tmp")),
            "{signal}: temporary file left: {files:?}"
        );
        let _ = fs::remove_file(dir.join("big.png"));
    }
    assert!(caught > 0, "the write was never caught in progress");
}

#[test]
fn a_long_legal_name_can_be_written() {
    let dir = TempDir::new("long");
    let name = format!("{}.png", "a".repeat(250));
    assert_eq!(name.len(), 254);
    let out = run_in(dir.path(), &with_small(&["--out", &name]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(dir.files(), [name]);
}

#[test]
fn the_image_name_must_say_png() {
    let dir = TempDir::new("jpg");
    for name in ["foo.jpg", "foo", "foo.png.txt"] {
        let out = run_in(dir.path(), &with_small(&["--out", name]));
        assert_refused(&out, name, "the name must end in .png");
    }
    assert!(dir.files().is_empty());
    let out = run_in(dir.path(), &with_small(&["--out", "FOO.PNG"]));
    assert!(out.status.success());
}
