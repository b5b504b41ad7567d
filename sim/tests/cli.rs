//! The command line end to end: every mode and mesh renders, the counters of
//! `--stats-json` add up, `--compare` finds what it should, bands change
//! nothing, and big meshes work up to the vertex limit.

use crate::common;

use common::{TempDir, int, run_ok, stats};
use glisten::ShadingMode;
use serde_json::{Map, Value};

const KEYS: [&str; 14] = [
    "frames",
    "triangles",
    "triangles_culled",
    "triangles_clipped",
    "triangles_rasterized",
    "triangles_blinn",
    "triangles_lambert",
    "triangles_gouraud",
    "pixels_shaded",
    "pixels_gouraud",
    "specular_evaluated",
    "specular_skipped",
    "specular_tested",
    "specular_significant",
];

/// The invariants every stats object must satisfy.
fn check(s: &Map<String, Value>, mode: ShadingMode, lights: u64, compare: bool) {
    let mut keys: Vec<&str> = KEYS.to_vec();
    if compare {
        keys.extend(["max_diff", "pixels_differing"]);
    }
    let mut got: Vec<&str> = s.keys().map(String::as_str).collect();
    got.sort_unstable();
    keys.sort_unstable();
    assert_eq!(got, keys, "exactly the documented keys");
    let triangles = int(s, "triangles");
    assert_eq!(
        int(s, "triangles_culled") + int(s, "triangles_rasterized"),
        triangles
    );
    assert!(int(s, "triangles_clipped") <= int(s, "triangles_rasterized"));
    assert_eq!(
        int(s, "triangles_blinn") + int(s, "triangles_lambert"),
        int(s, "triangles_rasterized")
    );
    let pairs = int(s, "pixels_shaded") * lights;
    assert_eq!(
        int(s, "specular_evaluated") + int(s, "specular_skipped"),
        pairs
    );
    assert!(int(s, "specular_tested") <= pairs);
    assert!(int(s, "pixels_shaded") > 0, "something is drawn");
    assert!(int(s, "triangles_gouraud") <= int(s, "triangles_lambert"));
    assert!(int(s, "pixels_gouraud") <= int(s, "pixels_shaded"));
    if mode != ShadingMode::Adaptive {
        // Only adaptive mode has the Gouraud tier.
        assert_eq!(int(s, "triangles_gouraud"), 0);
        assert_eq!(int(s, "pixels_gouraud"), 0);
    }
    match mode {
        ShadingMode::Blinn => {
            assert_eq!(int(s, "specular_evaluated"), pairs);
            assert_eq!(int(s, "triangles_lambert"), 0);
        }
        ShadingMode::Cutoff => assert_eq!(int(s, "triangles_lambert"), 0),
        ShadingMode::Lambert => {
            assert_eq!(int(s, "specular_evaluated"), 0);
            assert_eq!(int(s, "triangles_blinn"), 0);
        }
        ShadingMode::Adaptive | ShadingMode::Paper => {}
    }
    let significant = &s["specular_significant"];
    if mode == ShadingMode::Blinn || compare {
        let floor = significant
            .as_u64()
            .expect("specular_significant is filled");
        assert!(floor <= pairs);
        if mode == ShadingMode::Adaptive {
            // Adaptive evaluates every significant term (the floor).
            assert!(int(s, "specular_evaluated") >= floor);
        }
    } else {
        assert!(significant.is_null(), "specular_significant is null");
    }
}

#[test]
fn every_mode_and_mesh_renders_with_consistent_counters() {
    let dir = TempDir::new("modes");
    for mesh in ["teapot", "sphere", "icosphere", "torus"] {
        for mode in ShadingMode::ALL {
            let s = stats(
                dir.path(),
                &["--mesh", mesh, "--mode", mode.name(), "--size", "40x32"],
            );
            check(&s, mode, 1, false);
            assert_eq!(int(&s, "frames"), 1);
        }
    }
}

#[test]
fn turntables_sum_over_frames_and_compare_adds_its_keys() {
    let dir = TempDir::new("turntable");
    let one = stats(dir.path(), &["--mesh", "icosphere:4", "--size", "32x32"]);
    let s = stats(
        dir.path(),
        &[
            "--mesh",
            "icosphere:4",
            "--size",
            "32x32",
            "--frames",
            "5",
            "--compare",
            "--light",
            "0,1,1",
            "--light",
            "-1,0,0.2",
            "--light",
            "0.3,-0.4,1",
        ],
    );
    check(&s, ShadingMode::Adaptive, 3, true);
    assert_eq!(int(&s, "frames"), 5);
    assert_eq!(int(&s, "triangles"), 5 * int(&one, "triangles"));
    assert!(
        int(&s, "max_diff") <= 1,
        "adaptive is within 1 LSB of blinn"
    );
    let blinn = stats(
        dir.path(),
        &[
            "--mesh", "teapot", "--size", "48x48", "--mode", "blinn", "--frames", "3",
        ],
    );
    check(&blinn, ShadingMode::Blinn, 1, false);
    let compared = stats(
        dir.path(),
        &[
            "--mesh",
            "teapot",
            "--size",
            "48x48",
            "--frames",
            "3",
            "--compare",
        ],
    );
    // The floor comes from the blinn reference render.
    assert_eq!(
        compared["specular_significant"],
        blinn["specular_significant"]
    );
}

#[test]
fn compare_is_within_one_lsb_for_adaptive_in_both_formats() {
    let dir = TempDir::new("adaptive");
    for format in ["rgb565", "rgb888"] {
        for n in ["8", "512"] {
            let s = stats(
                dir.path(),
                &[
                    "--mesh",
                    "teapot",
                    "--size",
                    "64x64",
                    "--format",
                    format,
                    "--shininess",
                    n,
                    "--frames",
                    "4",
                    "--compare",
                ],
            );
            check(&s, ShadingMode::Adaptive, 1, true);
            assert!(int(&s, "max_diff") <= 1, "{format} n={n}: {s:?}");
        }
    }
}

/// A light whose half vector (with the viewer at +z) passes through the
/// centre of a front-facing triangle of the coarse 12x6 UV sphere, at yaw
/// and pitch 0 (the pose is then a pure translation, so model directions
/// are view directions).
fn light_through_face_centre() -> String {
    let mesh = glisten_sim::meshes::built_in("sphere:12x6").unwrap();
    let normal = |i: u16| {
        let n = mesh.normals[usize::from(i)];
        [n.x, n.y, n.z].map(|c| f64::from(c) / 16384.0)
    };
    let centre = |t: &[u16; 3]| {
        let s: [f64; 3] = std::array::from_fn(|k| t.iter().map(|&i| normal(i)[k]).sum());
        let len = s.iter().map(|c| c * c).sum::<f64>().sqrt();
        s.map(|c| c / len)
    };
    // The triangle facing the viewer most squarely, off the axis so that the
    // highlight is not on a vertex.
    let m = mesh
        .triangles
        .iter()
        .map(centre)
        .filter(|m| m[2] < 0.95)
        .max_by(|a, b| a[2].total_cmp(&b[2]))
        .unwrap();
    // L = 2 (m.V) m - V, the reflection of V = +z about m.
    let l = [
        2.0 * m[2] * m[0],
        2.0 * m[2] * m[1],
        2.0 * m[2] * m[2] - 1.0,
    ];
    format!("{:.6},{:.6},{:.6}", l[0], l[1], l[2])
}

#[test]
fn paper_loses_the_highlight_inside_a_coarse_sphere_face() {
    let dir = TempDir::new("paper");
    let light = light_through_face_centre();
    let args = |mode: &'static str| {
        [
            "--mesh",
            "sphere:12x6",
            "--size",
            "96x96",
            "--shininess",
            "1000",
            "--yaw",
            "0",
            "--pitch",
            "0",
            "--light",
            light.as_str(),
            "--mode",
            mode,
            "--compare",
        ]
        .map(String::from)
    };
    let run = |mode: &'static str| {
        let a = args(mode);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        stats(dir.path(), &a)
    };
    let adaptive = run("adaptive");
    let paper = run("paper");
    check(&adaptive, ShadingMode::Adaptive, 1, true);
    check(&paper, ShadingMode::Paper, 1, true);
    assert!(int(&adaptive, "max_diff") <= 1, "{adaptive:?}");
    assert!(
        int(&adaptive, "specular_significant") > 20,
        "a real highlight"
    );
    assert!(int(&paper, "max_diff") >= 10, "paper misses it: {paper:?}");
    assert!(int(&paper, "pixels_differing") > 20, "{paper:?}");
}

#[test]
fn bands_change_nothing() {
    let dir = TempDir::new("bands");
    let whole = stats(
        dir.path(),
        &["--mesh", "torus", "--size", "50x40", "--yaw", "20"],
    );
    let image = std::fs::read(dir.join("out.png")).unwrap();
    for band in ["1", "7", "40", "1000"] {
        let banded = stats(
            dir.path(),
            &[
                "--mesh", "torus", "--size", "50x40", "--yaw", "20", "--band", band,
            ],
        );
        assert_eq!(banded, whole, "band {band}");
        assert_eq!(
            std::fs::read(dir.join("out.png")).unwrap(),
            image,
            "band {band}"
        );
    }
}

#[test]
fn default_run_writes_glisten_png_and_prints_the_table() {
    let dir = TempDir::new("default");
    let out = run_ok(dir.path(), &["--size", "48x48"]);
    assert_eq!(dir.files(), ["glisten.png"]);
    for key in KEYS {
        assert!(out.contains(key), "table lists {key}:\n{out}");
    }
    assert!(out.contains("teapot"), "{out}");
}

#[test]
fn compare_with_out_writes_the_diff_image() {
    let dir = TempDir::new("diff");
    run_ok(
        dir.path(),
        &[
            "--mesh",
            "sphere:12x6",
            "--size",
            "40x40",
            "--mode",
            "lambert",
            "--compare",
            "--out",
            "x.png",
            "--scale",
            "2",
        ],
    );
    assert_eq!(dir.files(), ["x.diff.png", "x.png"]);
    let diff = embedded_graphics_simulator::SimulatorDisplay::<
        embedded_graphics::pixelcolor::Rgb888,
    >::load_png(dir.join("x.diff.png"))
    .unwrap();
    use embedded_graphics::prelude::OriginDimensions;
    assert_eq!(diff.size(), embedded_graphics::prelude::Size::new(80, 80));
}

/// A flat grid OBJ (no normals) of `w x h` vertices.
fn grid_obj(w: usize, h: usize) -> String {
    let mut s = String::new();
    for y in 0..h {
        for x in 0..w {
            let z = ((x * 7 + y * 3) % 5) as f64 * 0.01;
            s.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    for y in 0..h - 1 {
        for x in 0..w - 1 {
            let i = y * w + x + 1;
            s.push_str(&format!("f {} {} {} {}\n", i, i + 1, i + w + 1, i + w));
        }
    }
    s
}

#[test]
fn meshes_up_to_the_vertex_limit_work_and_beyond_it_fail_clearly() {
    let dir = TempDir::new("big");
    // 65,536 vertices and 130,050 triangles.
    std::fs::write(dir.join("big.obj"), grid_obj(256, 256)).unwrap();
    let s = stats(
        dir.path(),
        &["--mesh", "big.obj", "--size", "32x32", "--pitch", "0"],
    );
    assert_eq!(int(&s, "triangles"), 130_050);
    check(&s, ShadingMode::Adaptive, 1, false);
    std::fs::write(dir.join("bigger.obj"), grid_obj(257, 256)).unwrap();
    let out = common::run_in(dir.path(), &["--mesh", "bigger.obj", "--out", "x.png"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("65792 vertices") && err.contains("at most 65536"),
        "{err}"
    );
    assert!(!dir.join("x.png").exists());
}

#[test]
#[ignore = "needs ../shared/meshes"]
fn shared_meshes_load_and_render() {
    // Reads ../shared/meshes/ (teapot.obj without normals, suzanne.obj with
    // quads and normals, spot.obj with texture coordinates); skipped when the
    // directory is absent.
    let meshes = glisten_tests::shared_meshes_dir();
    if !meshes.is_dir() {
        println!("skipped: ../shared/meshes/ is absent");
        return;
    }
    let dir = TempDir::new("shared");
    for name in ["teapot.obj", "suzanne.obj", "spot.obj"] {
        let path = meshes.join(name);
        let path = path.to_str().unwrap();
        let s = stats(
            dir.path(),
            &[
                "--mesh",
                path,
                "--size",
                "64x64",
                "--frames",
                "3",
                "--compare",
            ],
        );
        check(&s, ShadingMode::Adaptive, 1, true);
        assert!(int(&s, "max_diff") <= 1, "{name}: {s:?}");
        assert!(int(&s, "pixels_shaded") > 3 * 300, "{name} covers the view");
    }
}

#[test]
fn cargo_run_at_the_root_runs_the_simulator() {
    // `cargo run` picks the one binary of the workspace's default members:
    // it must be glisten-sim's (the root package, a default member too, so
    // that `cargo bench` at the root still sees it, has none).
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(common::package_dir().join(".."))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).unwrap();
    let defaults: Vec<&str> = meta["workspace_default_members"]
        .as_array()
        .expect("cargo reports the default members")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let mut binaries = Vec::new();
    for package in meta["packages"].as_array().unwrap() {
        if !defaults.contains(&package["id"].as_str().unwrap()) {
            continue;
        }
        for target in package["targets"].as_array().unwrap() {
            if target["kind"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k == "bin")
            {
                binaries.push(target["name"].as_str().unwrap().to_string());
            }
        }
    }
    assert_eq!(binaries, ["glisten-sim"], "default members: {defaults:?}");
}
#[test]
fn the_readme_command_shows_paper_missing_the_highlight() {
    // The README gives the command (the light through a face centre, as
    // computed above) and the figures it prints; both must stay true.
    let readme = std::fs::read_to_string(common::package_dir().join("../README.md")).unwrap();
    let start = readme
        .find("<!-- paper-command -->")
        .expect("README marks the paper command");
    let end = readme[start..]
        .find("<!-- end paper-command -->")
        .expect("and its end")
        + start;
    let block = &readme[start..end];
    let command: String = block
        .lines()
        .skip_while(|l| !l.starts_with("cargo run --release --"))
        .take_while(|l| !l.starts_with("```"))
        .map(|l| l.trim_end_matches('\\').trim())
        .collect::<Vec<_>>()
        .join(" ");
    let args: Vec<&str> = command
        .strip_prefix("cargo run --release --")
        .expect("a cargo run command")
        .split_whitespace()
        .filter(|a| !a.starts_with("--out") && !a.ends_with(".png"))
        .collect();
    let light = light_through_face_centre();
    assert!(
        args.contains(&light.as_str()),
        "README light {args:?} != {light}"
    );
    let dir = TempDir::new("readme-paper");
    let s = stats(dir.path(), &args);
    check(&s, ShadingMode::Paper, 1, true);
    let figures: Vec<(&str, u64)> = block
        .lines()
        .skip_while(|l| !l.starts_with("```text"))
        .skip(1)
        .take_while(|l| !l.starts_with("```"))
        .filter_map(|l| {
            let mut parts = l.split_whitespace();
            Some((parts.next()?, parts.next()?.parse().ok()?))
        })
        .collect();
    assert!(figures.len() >= 4, "README lists the figures: {figures:?}");
    for (key, value) in figures {
        assert_eq!(int(&s, key), value, "README figure {key}");
    }
    assert!(int(&s, "max_diff") >= 10, "paper misses the highlight");
}

#[test]
fn help_lists_every_key_of_the_window() {
    let dir = TempDir::new("help");
    let help = run_ok(dir.path(), &["--help"]);
    let flat = help.split_whitespace().collect::<Vec<_>>().join(" ");
    for (keys, what) in glisten_sim::live::KEYS {
        assert!(flat.contains(keys), "--help lists {keys}:\n{help}");
        assert!(flat.contains(what), "--help says what {keys} does:\n{help}");
    }
    for key in ["b l c a p", "] [", "Escape", "space"] {
        assert!(flat.contains(key), "{key}");
    }
}
