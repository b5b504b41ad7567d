//! Helpers shared by the integration tests: running the built binary,
//! private temporary directories, and reading `--stats-json`.

#![allow(dead_code)] // Each test crate uses a different subset.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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

/// The shared meshes (`../shared/meshes/` beside the repository), if present.
pub fn shared_meshes() -> Option<PathBuf> {
    let dir = package_dir().join("../../shared/meshes");
    dir.is_dir().then_some(dir)
}

/// A fresh, empty directory for one test, removed when dropped.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new(test: &str) -> Self {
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
