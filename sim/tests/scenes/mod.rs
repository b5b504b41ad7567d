//! Scene files end to end (`--scene`): each kind of bad input is one line
//! naming the key, exit status 2, nothing written; a scene renders with the
//! counters its objects add up to; the built-in scenes render. A module of
//! the package's one test binary (`cargo test -p glisten-sim --test sim
//! scenes::`), as every file of `tests/` is.

use crate::common::{self, TempDir, data, int, run_in, run_ok, stats};

/// [`common::rejects`] in a directory named for a scene test.
fn rejects(test: &str, files: &[(&str, &str)], args: &[&str], messages: &[&str]) {
    common::rejects(&format!("scene-{test}"), files, args, messages);
}

/// A scene file `s.toml` of `text` is refused with `messages`.
fn rejects_scene(test: &str, text: &str, messages: &[&str]) {
    rejects(test, &[("s.toml", text)], &["--scene", "s.toml"], messages);
}

const TEAPOT: &str = "[[objects]]\nmesh = \"teapot:4\"\n";

#[test]
fn bad_values_and_unknown_keys_name_the_key() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "unknown-top",
            "backgorund = [0, 0, 0]\n",
            &["s.toml: backgorund: unknown key", "background"],
        ),
        (
            "background",
            "background = [0, 300, 0]\n",
            &["s.toml: background: expected three whole numbers in 0..=255"],
        ),
        (
            "ambient",
            "ambient = \"dim\"\n",
            &["s.toml: ambient: expected an array of three numbers"],
        ),
        (
            "fov",
            "[camera]\nfov_y = 200.0\n",
            &["s.toml: camera.fov_y: 200 is out of range", "1..=170"],
        ),
        (
            "far",
            "[camera]\nnear = 2.0\nfar = 1.0\n",
            &["s.toml: camera.far: must be beyond camera.near"],
        ),
        (
            "depth-ratio",
            "[camera]\nnear = 0.004\nfar = 30.0\n",
            &["s.toml: camera.far: far / near", "4096"],
        ),
        (
            "viewer",
            "[camera]\nviewer = \"near\"\n",
            &["s.toml: camera.viewer: 'near'", "\"infinite\" or \"local\""],
        ),
        (
            "camera-key",
            "[camera]\nlook_at = [0, 0, 0]\n",
            &["s.toml: camera.look_at: unknown key"],
        ),
        (
            "light-type",
            "[[lights]]\ntype = \"area\"\n",
            &["s.toml: lights[0].type: 'area'"],
        ),
        (
            "light-key",
            "[[lights]]\ntype = \"directional\"\ndirection = [0, 1, 0]\ncolour = [1, 1, 1]\n",
            &["s.toml: lights[0].colour: unknown key"],
        ),
        (
            "direction",
            "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n",
            &["s.toml: lights[0].direction: a direction must not be zero"],
        ),
        (
            "intensity",
            "[[lights]]\ntype = \"directional\"\ndirection = [0, 1, 0]\nintensity = [1, -1, 1]\n",
            &["s.toml: lights[0].intensity: each component must be within 0..=16"],
        ),
        (
            "attenuation",
            "[[lights]]\ntype = \"point\"\nposition = [0, 2, 0]\nattenuation = [0, 0, 0]\n",
            &["s.toml: lights[0].attenuation", "must not all be zero"],
        ),
        (
            "cone",
            "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner = 35\nouter = 30\n",
            &["s.toml: lights[0].inner: 35 is beyond lights[0].outer (30)"],
        ),
        (
            "cone-range",
            "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner = 10\nouter = 120\n",
            &["s.toml: lights[0].outer: 120 is out of range"],
        ),
        (
            "object-key",
            "[[objects]]\nmesh = \"teapot:4\"\nsize = 2\n",
            &["s.toml: objects[0].size: unknown key"],
        ),
        (
            "scale",
            "[[objects]]\nmesh = \"teapot:4\"\nscale = -1\n",
            &["s.toml: objects[0].scale: -1 is out of range"],
        ),
        (
            "fit",
            "[[objects]]\nmesh = \"teapot:4\"\nfit = \"yes\"\n",
            &["s.toml: objects[0].fit: expected true or false"],
        ),
        (
            "material",
            "[[objects]]\nmesh = \"teapot:4\"\nmaterial = { kd = 20 }\n",
            &["s.toml: objects[0].material.kd: 20 is out of range"],
        ),
        (
            "shininess",
            "[[objects]]\nmesh = \"teapot:4\"\nmaterial = { shininess = 5000 }\n",
            &["s.toml: objects[0].material.shininess", "1..=2048"],
        ),
        (
            "colour",
            "[[objects]]\nmesh = \"teapot:4\"\nmaterial = { color = [2, 0, 0] }\n",
            &["s.toml: objects[0].material.color: each component must be within 0..=1"],
        ),
        (
            "mesh-missing",
            "[[objects]]\nscale = 1.0\n",
            &["s.toml: objects[0].mesh: missing"],
        ),
        (
            "syntax",
            "background = [0, 0,, 0]\n",
            &["s.toml: not valid TOML at line 1"],
        ),
    ];
    for (test, text, messages) in cases {
        // The objects come last, after any [camera] or [[lights]] table.
        let text = if text.contains("[[objects]]") {
            text.to_string()
        } else {
            format!("{text}{TEAPOT}")
        };
        rejects_scene(test, &text, messages);
    }
}

#[test]
fn missing_files_and_meshes() {
    rejects_scene(
        "no-objects",
        "background = [0, 0, 0]\n",
        &["s.toml: objects: missing"],
    );
    rejects(
        "no-file",
        &[],
        &["--scene", "nowhere.toml"],
        &["cannot read scene file nowhere.toml"],
    );
    rejects(
        "unknown-name",
        &[],
        &["--scene", "gemz"],
        &["unknown scene 'gemz'", "gems"],
    );
    rejects(
        "directory",
        &[],
        &["--scene", "."],
        &["cannot read scene file .: it is a directory"],
    );
    rejects_scene(
        "no-obj",
        "[[objects]]\nmesh = \"models/missing.obj\"\n",
        &[
            "s.toml: objects[0].mesh: 'models/missing.obj'",
            "does not exist",
        ],
    );
    rejects_scene(
        "bad-built-in",
        "[[objects]]\nmesh = \"torus:big\"\n",
        &["s.toml: objects[0].mesh: bad resolution 'big' for torus"],
    );
    rejects(
        "bad-obj",
        &[
            ("s.toml", "[[objects]]\nmesh = \"m.obj\"\n"),
            ("m.obj", "v 0 0 0\nf 1 2 3\n"),
        ],
        &["--scene", "s.toml"],
        &["s.toml: objects[0].mesh: "],
    );
}

#[test]
fn bad_point_and_spot_lights_name_the_key() {
    let point = "[[lights]]\ntype = \"point\"\nposition = [1, 2, 1]\n";
    let cases: &[(&str, String, &[&str])] = &[
        (
            "point-intensity",
            format!("{point}intensity = [1, -0.5, 1]\n"),
            &["s.toml: lights[0].intensity: each component must be within 0..=16"],
        ),
        (
            "point-a",
            format!("{point}attenuation = [0, 0, 1]\n"),
            &["s.toml: lights[0].attenuation: a of 1 / (a + b d + c d^2) must be above 0"],
        ),
        (
            "point-negative",
            format!("{point}attenuation = [1, -1, 0]\n"),
            &["s.toml: lights[0].attenuation", "must not be negative"],
        ),
        (
            "point-brightest",
            format!("{point}intensity = [2, 2, 2]\nattenuation = [0.1, 0, 1]\n"),
            &["s.toml: lights[0].attenuation: the light at d = 0, intensity / a, is 20"],
        ),
        (
            "spot-missing-direction",
            "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ninner = 10\nouter = 20\n".into(),
            &["s.toml: lights[0].direction: missing"],
        ),
        (
            "spot-zero-direction",
            "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, 0, 0]\ninner = 10\nouter = 20\n".into(),
            &["s.toml: lights[0].direction: a direction must not be zero"],
        ),
        (
            "spot-outer-zero",
            "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner = 0\nouter = 0\n".into(),
            &["s.toml: lights[0].outer: the outer cone angle must be above 0 degrees"],
        ),
        (
            "spot-intensity",
            "[[lights]]\ntype = \"directional\"\ndirection = [0, 1, 0]\n\
             [[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner = 10\nouter = 20\nintensity = [-1, 1, 1]\n".into(),
            &["s.toml: lights[1].intensity: each component must be within 0..=16"],
        ),
        // Beyond what the core takes from the camera, 4096 units on an axis.
        (
            "point-far",
            "[[lights]]\ntype = \"point\"\nposition = [5000, 0, 0]\n".into(),
            &["s.toml: lights[0].position: more than 4096 units from the camera"],
        ),
        // Within 16 alone, but not times the material's kd: the core's
        // limit, named by the light's entry (the core numbers the
        // directional light first) and the object.
        (
            "point-times-kd",
            "[[lights]]\ntype = \"point\"\nposition = [1, 2, 1]\nintensity = [12, 12, 12]\n\
             [[lights]]\ntype = \"directional\"\ndirection = [0, 1, 0]\n\
             [[objects]]\nmesh = \"teapot:4\"\nmaterial = { color = [1, 1, 1], kd = 2 }\n".into(),
            &[
                "s.toml: lights[0]: intensity times coefficient must stay below 16",
                "objects[0].material",
            ],
        ),
    ];
    for (test, text, messages) in cases {
        let text = if text.contains("[[objects]]") {
            text.clone()
        } else {
            format!("{text}{TEAPOT}")
        };
        rejects_scene(test, &text, messages);
    }
}

/// Renders scene `text` (with `extra` options) at 64x48 in `dir` with
/// `--compare`: its stats, and the pixels of `out.png`.
fn render_scene(
    dir: &TempDir,
    text: &str,
    extra: &[&str],
) -> (serde_json::Map<String, serde_json::Value>, Vec<u8>) {
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let mut args = vec!["--scene", "s.toml", "--size", "64x48", "--compare"];
    args.extend_from_slice(extra);
    let s = stats(dir.path(), &args);
    (s, std::fs::read(dir.join("out.png")).unwrap())
}

/// Checks the counters of a scene of `lights` lights: adaptive within 1
/// LSB of blinn, every (pixel, light) pair counted once, some specular
/// terms evaluated.
fn plausible(test: &str, s: &serde_json::Map<String, serde_json::Value>, lights: u64) {
    let shaded = int(s, "pixels_shaded");
    assert!(shaded > 300, "{test}: {s:?}");
    assert!(int(s, "max_diff") <= 1, "{test}: {s:?}");
    assert_eq!(
        int(s, "specular_evaluated") + int(s, "specular_skipped"),
        lights * shaded,
        "{test}: {s:?}"
    );
    assert!(int(s, "specular_evaluated") > 0, "{test}: {s:?}");
}

#[test]
fn point_and_spot_lights_and_a_local_viewer_render() {
    let dir = TempDir::new("scene-lights");
    let point = |attenuation: &str| {
        format!(
            "[[lights]]\ntype = \"point\"\nposition = [1.0, 1.5, 2.0]\nintensity = [1.2, 1.2, 1.2]\nattenuation = {attenuation}\n{TEAPOT}"
        )
    };
    let (s, near) = render_scene(&dir, &point("[1.0, 0.0, 0.1]"), &[]);
    plausible("point", &s, 1);
    // The attenuation dims it.
    let (s, dim) = render_scene(&dir, &point("[1.0, 0.0, 2.0]"), &[]);
    assert!(int(&s, "max_diff") <= 1, "{s:?}");
    assert!(near != dim, "the attenuation changes nothing");
    // The light stays where it is as the camera orbits: each frame is
    // within 1 LSB of blinn.
    let (s, _) = render_scene(&dir, &point("[1.0, 0.0, 0.1]"), &["--frames", "4"]);
    assert_eq!(int(&s, "frames"), 4);
    assert!(int(&s, "max_diff") <= 1, "{s:?}");
    assert!(int(&s, "specular_evaluated") > 0, "{s:?}");

    // A spot straight above the teapot, pointing down; then pointing away,
    // up: only ambient light, no specular term.
    let spot = |direction: &str| {
        format!(
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 2.5, 0.5]\ndirection = {direction}\ninner = 25.0\nouter = 35.0\nintensity = [1.5, 1.5, 1.5]\n{TEAPOT}"
        )
    };
    let (s, down) = render_scene(&dir, &spot("[0.0, -1.0, -0.2]"), &[]);
    plausible("spot", &s, 1);
    let (s, up) = render_scene(&dir, &spot("[0.0, 1.0, 0.0]"), &[]);
    assert!(int(&s, "pixels_shaded") > 300, "{s:?}");
    assert_eq!(int(&s, "specular_evaluated"), 0, "{s:?}");
    assert!(down != up, "the spot's direction changes nothing");

    // A near viewer: H per pixel, so the highlights move.
    let directional = format!(
        "[[lights]]\ntype = \"directional\"\ndirection = [-1.0, 1.0, 1.0]\n\
         [[lights]]\ntype = \"point\"\nposition = [1.0, 1.5, 2.0]\n{TEAPOT}"
    );
    let (s, infinite) = render_scene(&dir, &directional, &[]);
    plausible("infinite", &s, 2);
    let (s, local) = render_scene(
        &dir,
        &format!("[camera]\nviewer = \"local\"\n{directional}"),
        &[],
    );
    plausible("local", &s, 2);
    assert!(local != infinite, "the local viewer changes nothing");
    // In blinn mode too, in bands.
    let (s, banded) = render_scene(
        &dir,
        &format!("[camera]\nviewer = \"local\"\n{directional}"),
        &["--band", "7"],
    );
    assert!(int(&s, "max_diff") <= 1, "{s:?}");
    assert!(banded == local, "bands change the pixels");
}

#[test]
fn flags_that_a_scene_replaces_are_refused_beside_it() {
    for flag in [
        &["--mesh", "torus"][..],
        &["--light", "0,1,0"],
        &["--yaw", "30"],
        &["--pitch", "10"],
        &["--distance", "4"],
        &["--ks", "0.5"],
    ] {
        let mut args = vec!["--scene", "gems"];
        args.extend_from_slice(flag);
        rejects(
            &format!("flag{}", flag[0].trim_start_matches('-')),
            &[],
            &args,
            &["cannot be used with", flag[0]],
        );
    }
}

#[test]
fn the_window_shows_scenes() {
    // The command line takes --window beside --scene now.
    for scene in ["gems", "floor", "s.toml"] {
        let cli =
            glisten_sim::cli::Cli::try_parse_from(["glisten-sim", "--window", "--scene", scene])
                .unwrap();
        assert!(cli.render.window);
        assert_eq!(cli.render.scene.as_deref(), Some(scene));
    }
    // What a headless run can see: the scene is read, then the window is
    // what is missing (the feature, or a display), never a conflict.
    let display =
        std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some();
    let expected = if !cfg!(feature = "window") {
        "--window needs the `window` feature"
    } else if !display {
        "--window needs a display"
    } else {
        println!("skipped: a display is there, a window would open");
        return;
    };
    let dir = TempDir::new("scene-window");
    let out = run_in(dir.path(), &["--window", "--scene", "gems"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(expected), "{err}");
    assert!(!err.contains("cannot be used with"), "{err}");
    assert!(dir.files().is_empty());
    // A bad scene is still named first.
    std::fs::write(dir.join("s.toml"), "colour = 1\n").unwrap();
    let out = run_in(dir.path(), &["--window", "--scene", "s.toml"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("s.toml: colour: unknown key"), "{err}");
}

/// The scene of `tests/data/scene.toml`: a teapot, an OBJ with its own
/// materials (two objects for the core) and a sphere of one material.
#[test]
fn a_scene_renders_with_the_counters_of_its_objects() {
    let dir = TempDir::new("scene-counters");
    let scene = data("scene.toml");
    let scene = scene.to_str().unwrap();
    let s = stats(dir.path(), &["--scene", scene, "--size", "64x48"]);
    assert_eq!(int(&s, "frames"), 1);
    // Every object's triangles are counted, once.
    let pair = data("pair.obj");
    let triangles_of = |mesh: &str| {
        int(
            &stats(dir.path(), &["--mesh", mesh, "--size", "8x8"]),
            "triangles",
        )
    };
    let expected = triangles_of("teapot:4")
        + triangles_of(pair.to_str().unwrap())
        + triangles_of("sphere:12x6");
    let triangles = int(&s, "triangles");
    assert_eq!(triangles, expected, "{s:?}");
    assert_eq!(
        int(&s, "triangles_culled") + int(&s, "triangles_rasterized"),
        triangles
    );
    assert!(int(&s, "pixels_shaded") > 300, "{s:?}");
    // Two lights: each shaded pixel is two specular pairs.
    assert_eq!(
        int(&s, "specular_evaluated") + int(&s, "specular_skipped"),
        2 * int(&s, "pixels_shaded")
    );
    // The report names the objects: pair.obj renders as one object per
    // material range.
    let out = run_ok(
        dir.path(),
        &["--scene", scene, "--size", "64x48", "--out", "x.png"],
    );
    // Each mesh's vertices once, as `--mesh` reports them.
    let vertices_of = |mesh: &str| -> u64 {
        let out = run_ok(
            dir.path(),
            &["--mesh", mesh, "--size", "8x8", "--out", "m.png"],
        );
        let head = out.split(" vertices").next().unwrap();
        head.rsplit(' ').next().unwrap().parse().unwrap()
    };
    let vertices =
        vertices_of("teapot:4") + vertices_of(pair.to_str().unwrap()) + vertices_of("sphere:12x6");
    assert!(
        out.starts_with(&format!("{scene}: 4 objects, {vertices} vertices, {triangles} triangles; 64x48 rgb565, adaptive, 2 lights, 4 materials, 1 frame\n")),
        "{out}"
    );

    // Bands and the orbit: the same counters in bands; over 4 frames the
    // camera turns about the target, so the frames differ.
    let banded = stats(
        dir.path(),
        &["--scene", scene, "--size", "64x48", "--band", "5"],
    );
    assert_eq!(banded, s);
    let orbit = stats(
        dir.path(),
        &[
            "--scene",
            scene,
            "--size",
            "64x48",
            "--frames",
            "4",
            "--compare",
        ],
    );
    assert_eq!(int(&orbit, "frames"), 4);
    assert_eq!(int(&orbit, "triangles"), 4 * triangles);
    assert!(
        int(&orbit, "max_diff") <= 1,
        "adaptive is within 1 LSB of blinn"
    );
    assert_ne!(int(&orbit, "pixels_shaded"), 4 * int(&s, "pixels_shaded"));
}

/// A scene of one object, seen by the demo camera (at 3.3, clip planes 1.5
/// either side of the model), renders exactly what `--mesh` renders
/// without the turntable's tilt: the same pose, the same pixels, the same
/// counters.
#[test]
fn a_scene_of_the_demo_renders_what_the_mesh_options_render() {
    let dir = TempDir::new("scene-demo");
    for yaw in ["0", "30", "-100"] {
        let text = format!(
            "[camera]\nnear = 1.8\nfar = 4.8\n[[objects]]\nmesh = \"teapot:4\"\nrotation = [0, {yaw}, 0]\n"
        );
        std::fs::write(dir.join("demo.toml"), text).unwrap();
        let scene = stats(
            dir.path(),
            &["--scene", "demo.toml", "--size", "64x64", "--compare"],
        );
        let scene_png = std::fs::read(dir.join("out.png")).unwrap();
        let mesh = stats(
            dir.path(),
            &[
                "--mesh",
                "teapot:4",
                "--pitch",
                "0",
                "--yaw",
                yaw,
                "--size",
                "64x64",
                "--compare",
            ],
        );
        let mesh_png = std::fs::read(dir.join("out.png")).unwrap();
        assert_eq!(scene, mesh, "yaw {yaw}");
        assert!(scene_png == mesh_png, "yaw {yaw}: the images differ");
    }
}

#[test]
fn the_built_in_scenes_render() {
    let dir = TempDir::new("scene-gems");
    let s = stats(
        dir.path(),
        &[
            "--scene",
            "gems",
            "--size",
            "96x64",
            "--compare",
            "--format",
            "rgb888",
        ],
    );
    assert!(int(&s, "pixels_shaded") > 500, "{s:?}");
    assert!(int(&s, "max_diff") <= 1);
    let out = run_ok(
        dir.path(),
        &["--scene", "gems", "--size", "48x32", "--out", "g.png"],
    );
    assert!(out.starts_with("gems: 5 objects, "), "{out}");
    assert!(out.contains("2 lights, 5 materials"), "{out}");
}

/// The teapot on a floor under a point light, the camera 0.85 above the
/// floor: the floor's cell under the camera reaches from behind it into
/// view, so it is clipped at the near plane (0.1), and must still cover the
/// whole lower part of the image (no wedge, no cracks).
#[test]
fn the_floor_scene_is_clipped_and_covers_the_lower_image() {
    use embedded_graphics::pixelcolor::Rgb888;
    use embedded_graphics::prelude::{Point, RgbColor};
    use embedded_graphics_simulator::SimulatorDisplay;

    let dir = TempDir::new("scene-floor");
    let s = stats(
        dir.path(),
        &[
            "--scene",
            "floor",
            "--size",
            "96x64",
            "--compare",
            "--format",
            "rgb888",
        ],
    );
    assert!(int(&s, "triangles_clipped") > 0, "{s:?}");
    assert!(int(&s, "max_diff") <= 1, "{s:?}");
    assert!(int(&s, "pixels_shaded") > 96 * 64 / 3, "{s:?}");
    assert!(int(&s, "specular_evaluated") > 0, "{s:?}");
    let image: SimulatorDisplay<Rgb888> = SimulatorDisplay::load_png(dir.join("out.png")).unwrap();
    let background = Rgb888::new(10, 12, 20);
    // The horizon is near the middle; below 5/8 of the height every pixel
    // is floor (or teapot).
    for y in 40..64 {
        for x in 0..96 {
            let p = image.get_pixel(Point::new(x, y));
            assert!(p != background, "({x}, {y}) is background");
            assert!(p.r() > 0 || p.g() > 0, "({x}, {y}) is black");
        }
    }
    // The orbit: clipped every frame, within 1 LSB, in bands too.
    let orbit = stats(
        dir.path(),
        &[
            "--scene",
            "floor",
            "--size",
            "64x48",
            "--frames",
            "4",
            "--compare",
            "--band",
            "9",
        ],
    );
    assert!(int(&orbit, "triangles_clipped") >= 4, "{orbit:?}");
    assert!(int(&orbit, "max_diff") <= 1, "{orbit:?}");
    let out = run_ok(
        dir.path(),
        &["--scene", "floor", "--size", "48x32", "--out", "f.png"],
    );
    assert!(out.starts_with("floor: 2 objects, "), "{out}");
    assert!(out.contains("1 light, 2 materials"), "{out}");
}
