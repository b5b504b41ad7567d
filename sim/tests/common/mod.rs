//! Helpers shared by the integration tests of the binary: running it,
//! private temporary directories, and reading `--stats-json`. What the
//! workspace's tests share beyond this crate (where the shared meshes are)
//! is in the test-support crate, `glisten_tests`.

#![allow(dead_code)] // Not every helper is used today.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_glisten-sim");

/// The directory of the package (`sim/`).
pub fn package_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A test fixture in `sim/tests/data/`.
pub fn data(name: &str) -> PathBuf {
    package_dir().join("tests/data").join(name)
}

/// A fresh, empty directory for one test, removed when dropped.
pub struct TempDir(PathBuf);

/// The names [`TempDir::new`] was given in this process. Every test of the
/// package runs in one process (one test binary), so the name alone tells
/// two tests' directories apart: a name given twice is a test's mistake,
/// which would otherwise show as another test's files coming and going.
static TEMP_NAMES: Mutex<BTreeSet<String>> = Mutex::new(BTreeSet::new());

impl TempDir {
    /// The directory for the test named `test`: a name no other test gives.
    pub fn new(test: &str) -> Self {
        let fresh = TEMP_NAMES
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(test.to_string());
        assert!(
            fresh,
            "TempDir::new({test:?}) twice: each test needs a name of its own"
        );
        let dir = std::env::temp_dir().join(format!("glisten-sim-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// The names of the files in the directory, sorted.
    pub fn files(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the binary with `args` in `dir`.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Runs the binary and expects success; returns standard output.
pub fn run_ok(dir: &Path, args: &[&str]) -> String {
    let out = run_in(dir, args);
    assert!(
        out.status.success(),
        "glisten-sim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The `--stats-json` object of a run.
pub fn stats(dir: &Path, args: &[&str]) -> serde_json::Map<String, serde_json::Value> {
    let json = dir.join("stats.json");
    let mut all: Vec<&str> = args.to_vec();
    let json_arg = json.to_str().unwrap().to_string();
    all.extend(["--stats-json", &json_arg, "--out"]);
    let png = dir.join("out.png");
    let png_arg = png.to_str().unwrap().to_string();
    all.push(&png_arg);
    run_ok(dir, &all);
    let text = std::fs::read_to_string(&json).unwrap();
    match serde_json::from_str(&text).unwrap() {
        serde_json::Value::Object(map) => map,
        other => panic!("not an object: {other}"),
    }
}

/// An integer value of a stats object.
pub fn int(stats: &serde_json::Map<String, serde_json::Value>, key: &str) -> u64 {
    stats[key]
        .as_u64()
        .unwrap_or_else(|| panic!("{key} is not an integer: {}", stats[key]))
}

/// Runs the binary with `args` in `dir`, under a 2 GB address-space limit
/// (so a runaway allocation fails fast instead of swapping the machine), and
/// kills it after `seconds`; `None` if it had to be killed.
pub fn run_limited(dir: &Path, args: &[&str], seconds: u64) -> Option<Output> {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2000000 2>/dev/null; exec \"$0\" \"$@\"")
        .arg(BIN)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(seconds);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stdout = Vec::new();
            let mut stderr = Vec::new();
            child
                .stdout
                .take()
                .unwrap()
                .read_to_end(&mut stdout)
                .unwrap();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_end(&mut stderr)
                .unwrap();
            return Some(Output {
                status,
                stdout,
                stderr,
            });
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Checks a refusal: exit status 2 and one line on standard error that
/// contains `message`, no panic.
pub fn assert_refused(out: &Output, what: &str, message: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what}: {err}");
    assert_eq!(err.lines().count(), 1, "{what}: one line: {err}");
    assert!(
        err.contains(message),
        "{what}: expected '{message}' in: {err}"
    );
    assert!(!err.contains("panicked"), "{what}: {err}");
}

/// Makes a special file with a system command (`mkfifo NAME`, `mknod NAME c
/// 1 7`); false, after saying so on standard error, if it cannot.
pub fn make_special(dir: &Path, command: &str, args: &[&str]) -> bool {
    let ok = Command::new(command)
        .args(args)
        .current_dir(dir)
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        // Straight to the process's standard error, past the test harness's
        // capture of `eprintln!`, so the skip shows in a normal run.
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED part of a test: `{command} {}` failed (needs root or a filesystem that allows it)",
            args.join(" ")
        );
    }
    ok
}

/// Runs with `args` plus `--out` and `--stats-json` in a fresh directory
/// `test` holding only `files`, and checks the failure: status 2, one line
/// on stderr containing each of `messages`, no new file.
pub fn rejects(test: &str, files: &[(&str, &str)], args: &[&str], messages: &[&str]) {
    let dir = TempDir::new(test);
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let before = dir.files();
    let mut all = args.to_vec();
    all.extend(["--out", "out.png", "--stats-json", "s.json"]);
    let out = run_in(dir.path(), &all);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{test} {args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{test} {args:?}: one line: {err}");
    for message in messages {
        assert!(
            err.contains(message),
            "{test} {args:?}: expected '{message}' in: {err}"
        );
    }
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(dir.files(), before, "{test} {args:?}: no file written");
}
