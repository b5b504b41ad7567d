//! Stable-Rust fuzz targets for glisten and its simulator: bounded random
//! loops from a fixed seed, over a committed corpus, with overflow checks on
//! (the dev profile). `bash fuzz/run.sh` runs them all; see its header and
//! the README for longer runs.
//!
//! ```text
//! glisten-fuzz obj      [--seconds S] [--seed N]   OBJ loader: mutated corpus files
//! glisten-fuzz geometry [--seconds S] [--seed N] [--audit]   random meshes, poses, cameras
//! glisten-fuzz convert  [--seed N]                 convert: compile and render a sample
//! ```
//!
//! A failing case is written to `fuzz/crashes/` and the process exits with
//! status 1; a case is replayed with `--seed` and `--case` (printed).

mod strict;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use embedded_graphics::pixelcolor::{Rgb565, Rgb888};
use glisten::math::trig::Angle;
use glisten::math::{I16F16, Normal, Vec3};
use glisten::mesh::{MAX_COORDINATE, MAX_VERTICES, Triangle};
use glisten::setup::{Budget, DirectionalLight, Lighting, Material};
use glisten::{
    Camera, Mesh, OutputColor, Pose, RenderOptions, Scene, Shading, ShadingMode, TierTint,
};
use glisten_sim::meshes::{self, OwnedMesh};

/// A small, fast, seedable generator (SplitMix64).
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// Uniform in `lo..=hi`.
    fn range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next() % (hi - lo + 1) as u64) as i64
    }

    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }

    /// Uniform in `[lo, hi)`.
    fn float(&mut self, lo: f32, hi: f32) -> f32 {
        let unit = (self.next() >> 40) as f32 / (1u64 << 24) as f32;
        lo + (hi - lo) * unit
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Command-line options of every target.
#[derive(Debug)]
struct Options {
    target: String,
    seconds: f64,
    seed: u64,
    /// Replay one case.
    case: Option<u64>,
}

/// `--audit`: in blinn mode, also run the core's classifier audit and fail
/// if it calls a triangle Lambert that has a significant specular term.
static AUDIT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn parse_args() -> Result<Options, String> {
    let mut args = std::env::args().skip(1);
    let target = args
        .next()
        .ok_or("usage: glisten-fuzz obj|geometry|convert [--seconds S] [--seed N] [--case K]")?;
    let mut options = Options {
        target,
        seconds: 10.0,
        seed: 1,
        case: None,
    };
    while let Some(flag) = args.next() {
        if flag == "--audit" {
            AUDIT.store(true, std::sync::atomic::Ordering::Relaxed);
            continue;
        }
        let value = args.next().ok_or(format!("{flag} needs a value"))?;
        let bad = || format!("bad value '{value}' for {flag}");
        match flag.as_str() {
            "--seconds" => options.seconds = value.parse().map_err(|_| bad())?,
            "--seed" => options.seed = value.parse().map_err(|_| bad())?,
            "--case" => options.case = Some(value.parse().map_err(|_| bad())?),
            _ => return Err(format!("unknown option {flag}")),
        }
    }
    Ok(options)
}

fn main() -> ExitCode {
    let options = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let result = match options.target.as_str() {
        "obj" => run_loop(&options, obj_case),
        "geometry" => run_loop(&options, geometry_case),
        "convert" => convert_sample(&options),
        other => Err(format!("unknown target '{other}'")),
    };
    match result {
        Ok(summary) => {
            println!("{}: {summary}", options.target);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{}: FAILED: {e}", options.target);
            ExitCode::from(1)
        }
    }
}

/// One case of a target, made from a generator and the corpus.
type Case = fn(&mut Rng, &Corpus) -> CaseResult;

/// What one case did.
struct CaseResult {
    /// The input, saved if the case panics.
    input: Vec<u8>,
    /// The case's check, run inside `catch_unwind`: the pixels shaded if the
    /// case reached the renderer, or what failed.
    check: Box<dyn FnOnce() -> Result<Option<u64>, String>>,
}

/// The committed corpus (`fuzz/corpus/obj/*.obj`).
struct Corpus {
    files: Vec<Vec<u8>>,
}

fn fuzz_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load_corpus() -> Result<Corpus, String> {
    let dir = fuzz_dir().join("corpus/obj");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    names.sort();
    let files = names
        .iter()
        .map(|p| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display())))
        .collect::<Result<Vec<_>, _>>()?;
    if files.is_empty() {
        return Err(format!("no corpus in {}", dir.display()));
    }
    Ok(Corpus { files })
}

/// Runs `case` from `--seed` until `--seconds` are up (or once, with
/// `--case`); a panic or a failed check saves the input and stops.
fn run_loop(options: &Options, case: Case) -> Result<String, String> {
    let corpus = load_corpus()?;
    let start = Instant::now();
    let budget = Duration::from_secs_f64(options.seconds);
    let (mut cases, mut rendered, mut pixels) = (0u64, 0u64, 0u64);
    // Quiet panics, unless replaying one case: the failure is reported
    // below, with the case.
    let hook = std::panic::take_hook();
    if options.case.is_none() {
        std::panic::set_hook(Box::new(|_| {}));
    }
    let mut k = options.case.unwrap_or(0);
    loop {
        let mut rng = Rng::new(options.seed ^ k.wrapping_mul(0xA24B_AED4_963E_E407));
        let CaseResult { input, check } = case(&mut rng, &corpus);
        let outcome = catch_unwind(AssertUnwindSafe(check));
        let failure = match outcome {
            Ok(Ok(r)) => {
                if let Some(p) = r {
                    rendered += 1;
                    pixels += p;
                }
                None
            }
            Ok(Err(e)) => Some(e),
            Err(panic) => Some(
                panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "panic".into()),
            ),
        };
        cases += 1;
        if let Some(message) = failure {
            std::panic::set_hook(hook);
            let saved = save_crash(&options.target, options.seed, k, &input);
            return Err(format!(
                "case {k} (replay: --seed {} --case {k}): {message}; input saved to {saved}",
                options.seed
            ));
        }
        k += 1;
        if options.case.is_some() || start.elapsed() >= budget {
            break;
        }
    }
    std::panic::set_hook(hook);
    Ok(format!(
        "{cases} cases ({rendered} rendered, {pixels} pixels shaded) in {:.1} s, seed {}, no failure",
        start.elapsed().as_secs_f64(),
        options.seed
    ))
}

fn save_crash(target: &str, seed: u64, case: u64, input: &[u8]) -> String {
    let dir = fuzz_dir().join("crashes");
    let path = dir.join(format!("{target}-seed{seed}-case{case}"));
    match std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&path, input)) {
        Ok(()) => path.display().to_string(),
        Err(e) => format!("(not saved: {e})"),
    }
}

// ---------------------------------------------------------------- obj

/// Tokens the mutator inserts.
const TOKENS: &[&str] = &[
    "v ",
    "vn ",
    "vt ",
    "f ",
    "o x\n",
    "g y\n",
    "s 1\n",
    "usemtl",
    "usemtl \t",
    "mtllib /dev/zero",
    "mtllib",
    " ",
    "\t",
    "\n",
    "\r\n",
    "/",
    "//",
    "-",
    "+",
    "0",
    "1",
    "-1",
    "7",
    "65536",
    "65537",
    "4294967296",
    "1e38",
    "1e300",
    "1e305",
    "1e-300",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "-0",
    "#",
    "\\\n",
    "\u{0}",
    "\u{feff}",
    "\u{2028}",
    "é",
];

/// A random OBJ file: a mutated corpus file, or one made from scratch.
fn random_obj(rng: &mut Rng, corpus: &Corpus) -> Vec<u8> {
    if rng.chance(25) {
        return generated_obj(rng);
    }
    let mut bytes = rng.pick(&corpus.files).clone();
    for _ in 0..rng.range(1, 8) {
        let at = rng.below(bytes.len() + 1);
        match rng.below(7) {
            0 => {
                let t = rng.pick(TOKENS).as_bytes();
                bytes.splice(at..at, t.iter().copied());
            }
            1 if !bytes.is_empty() => {
                let end = (at + rng.below(16)).min(bytes.len());
                bytes.drain(at.min(end)..end);
            }
            2 if at < bytes.len() => bytes[at] ^= 1 << rng.below(8),
            3 if at < bytes.len() => bytes[at] = rng.next() as u8,
            4 => {
                // Duplicate a line.
                let text = bytes.clone();
                let lines: Vec<&[u8]> = text.split(|&b| b == b'\n').collect();
                let line = rng.pick(&lines).to_vec();
                bytes.splice(at..at, line.into_iter().chain([b'\n']));
            }
            5 => {
                // A number in a corner of its range.
                let t = *rng.pick(&["1e400", "-1e-400", "3.4e38", "0.0000001", "99999999999"]);
                bytes.splice(at..at, t.bytes());
            }
            _ => bytes.truncate(at),
        }
    }
    bytes
}

/// A random mesh written as OBJ: a strip of random points, with or
/// without normals, polygons of 3 to 5 corners, random index styles.
fn generated_obj(rng: &mut Rng) -> Vec<u8> {
    let n = rng.range(3, 40) as usize;
    let scale = *rng.pick(&[1e-6, 1.0, 100.0, 1e12]);
    let mut s = String::new();
    for _ in 0..n {
        let c: [f64; 3] = std::array::from_fn(|_| f64::from(rng.float(-1.0, 1.0)) * scale);
        s.push_str(&format!("v {} {} {}\n", c[0], c[1], c[2]));
    }
    let normals = rng.chance(40);
    if normals {
        for _ in 0..n {
            let c: [f32; 3] = std::array::from_fn(|_| rng.float(-1.0, 1.0));
            s.push_str(&format!("vn {} {} {}\n", c[0], c[1], c[2]));
        }
    }
    for _ in 0..rng.range(1, 60) {
        s.push('f');
        for _ in 0..rng.range(3, 5) {
            let i = rng.range(1, n as i64);
            let i = if rng.chance(20) { i - n as i64 - 1 } else { i };
            if normals {
                s.push_str(&format!(" {i}//{i}"));
            } else {
                s.push_str(&format!(" {i}"));
            }
        }
        s.push('\n');
    }
    s.into_bytes()
}

fn obj_case(rng: &mut Rng, corpus: &Corpus) -> CaseResult {
    let input = random_obj(rng, corpus);
    let bytes = input.clone();
    let mut render_rng = rng.clone();
    CaseResult {
        input,
        check: Box::new(move || {
            let Ok(loaded) = meshes::parse_obj(&bytes, "fuzz.obj".into()) else {
                return Ok(None);
            };
            let mesh = &loaded.mesh;
            let core = mesh
                .mesh()
                .map_err(|e| format!("loaded mesh invalid: {e}"))?;
            if mesh.positions.len() > MAX_VERTICES {
                return Err("more vertices than the core allows".into());
            }
            // Fitted to the unit sphere: no coordinate beyond 1 (plus rounding).
            if mesh
                .positions
                .iter()
                .any(|p| p.to_bits().iter().any(|c| c.unsigned_abs() > 65536 + 2))
            {
                return Err("a fitted position lies outside the unit sphere".into());
            }
            let source = glisten_sim::convert::rust_source(mesh, "fuzz.obj");
            if !source.contains(&format!("[glisten::math::Vec3; {}]", mesh.positions.len())) {
                return Err("convert output does not declare the positions".into());
            }
            render_random(&mut render_rng, core)
        }),
    }
}

// ---------------------------------------------------------------- geometry

/// A random mesh straight into the core's formats: any positions within its
/// coordinate range, random unit normals, random (even degenerate)
/// triangles; sometimes a built-in shape.
fn random_mesh(rng: &mut Rng) -> OwnedMesh {
    if rng.chance(15) {
        let spec = *rng.pick(&[
            "sphere:5x3",
            "sphere:12x6",
            "icosphere:2",
            "torus:9x5",
            "teapot:2",
        ]);
        if let Ok(mesh) = meshes::built_in(spec) {
            return mesh;
        }
    }
    let n = rng.range(1, 120) as usize;
    let limit = i64::from(MAX_COORDINATE) - 1;
    let extent = *rng.pick(&[1i64 << 8, 1 << 16, 1 << 20, limit]);
    let positions: Vec<Vec3> = (0..n)
        .map(|_| {
            let c: [i32; 3] = std::array::from_fn(|_| rng.range(-extent, extent) as i32);
            Vec3::from_bits(c[0], c[1], c[2])
        })
        .collect();
    let normals: Vec<Normal> = (0..n)
        .map(|_| {
            loop {
                let d: [i64; 3] = std::array::from_fn(|_| rng.range(-1 << 20, 1 << 20));
                if let Some(normal) = Normal::from_direction(d) {
                    break normal;
                }
            }
        })
        .collect();
    let triangles: Vec<Triangle> = (0..rng.range(1, 200))
        .map(|_| std::array::from_fn(|_| rng.below(n) as u16))
        .collect();
    OwnedMesh {
        name: "random".into(),
        positions,
        normals,
        triangles,
    }
}

fn geometry_case(rng: &mut Rng, _corpus: &Corpus) -> CaseResult {
    let mesh = random_mesh(rng);
    let input = format!("{mesh:?}").into_bytes();
    let mut render_rng = rng.clone();
    CaseResult {
        input,
        check: Box::new(move || {
            let Ok(core) = mesh.mesh() else {
                return Ok(None);
            };
            render_random(&mut render_rng, core)
        }),
    }
}

/// Renders `mesh` with a random camera, pose, material, lights, mode,
/// format and band height, twice (whole frame, then banded and binned),
/// into targets that panic on a pixel out of bounds or written twice, and
/// checks that both renders give every pixel once, the same image and the
/// same counters, and that the counters add up.
fn render_random(rng: &mut Rng, mesh: Mesh<'_>) -> Result<Option<u64>, String> {
    if rng.chance(50) {
        render_random_in::<Rgb565>(rng, mesh)
    } else {
        render_random_in::<Rgb888>(rng, mesh)
    }
}

fn render_random_in<C: OutputColor + embedded_graphics::pixelcolor::RgbColor>(
    rng: &mut Rng,
    mesh: Mesh<'_>,
) -> Result<Option<u64>, String> {
    let (w, h) = if rng.chance(5) {
        (*rng.pick(&[1u16, 2046]), *rng.pick(&[1u16, 3]))
    } else {
        (rng.range(1, 96) as u16, rng.range(1, 96) as u16)
    };
    let viewport = glisten::Viewport::new(w, h).ok_or("viewport")?;
    let near = rng.float(1.0 / 256.0, 4.0);
    let far = near * rng.float(1.01, 4000.0);
    let Ok(camera) = Camera::perspective(viewport, rng.float(1.0, 170.0), near, far.min(32767.0))
    else {
        return Ok(None);
    };
    let material = Material::new(
        [
            rng.float(0.0, 1.0),
            rng.float(0.0, 1.0),
            rng.float(0.0, 1.0),
        ],
        rng.float(0.0, 1.0),
        rng.float(0.0, 2.0),
        rng.float(0.0, 4.0),
        rng.range(1, 2048) as u16,
    );
    let mut lighting = Lighting::new([rng.float(0.0, 0.5); 3]);
    for _ in 0..rng.range(1, 4) {
        let d = [
            rng.float(-1.0, 1.0),
            rng.float(-1.0, 1.0),
            rng.float(-1.0, 1.0),
        ];
        lighting = match lighting.with_light(DirectionalLight::white(d, rng.float(0.0, 2.0))) {
            Ok(l) => l,
            Err(_) => return Ok(None),
        };
    }
    let Ok(shading) = Shading::<C>::new(&material, &lighting, Budget::default()) else {
        return Ok(None);
    };
    let yaw = Angle(rng.next() as u16);
    let pitch = Angle(rng.next() as u16);
    let distance = I16F16::from_num(rng.float(-2.0, 60.0));
    let pose = if rng.chance(50) {
        Pose::fit(&mesh, yaw, pitch, distance)
    } else {
        let pivot: [i32; 3] = std::array::from_fn(|_| rng.range(-(1 << 24), 1 << 24) as i32);
        let scale = I16F16::from_bits(rng.range(1, (128 << 16) - 1) as i32);
        Pose::turntable(
            Vec3::from_bits(pivot[0], pivot[1], pivot[2]),
            scale,
            yaw,
            pitch,
            distance,
        )
    };
    let mode = *rng.pick(&ShadingMode::ALL);
    let mut options = RenderOptions::new(C::BLACK).with_mode(mode);
    if rng.chance(20) {
        options.tier_tint = Some(TierTint::CMY);
    }
    options.audit = mode == ShadingMode::Blinn && AUDIT.load(std::sync::atomic::Ordering::Relaxed);
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let rows = rng.range(1, i64::from(h)) as u16;
    // At least a pair of bytes (fewer is a documented refusal).
    let bins = rng.range(2, 2 * mesh.triangle_count() as i64 + 2) as usize;
    let Some(whole) = strict::render(&scene, &pose, options, h, None)? else {
        return Ok(None);
    };
    let Some(banded) = strict::render(&scene, &pose, options, rows, Some(bins))? else {
        return Err("the pose rendered whole but not in bands".into());
    };
    if whole.stats != banded.stats {
        return Err(format!(
            "bands of {rows} rows with {bins} bin bytes change the counters: {:?} vs {:?}",
            whole.stats, banded.stats
        ));
    }
    if whole.pixels != banded.pixels {
        return Err(format!(
            "bands of {rows} rows with {bins} bin bytes change the image"
        ));
    }
    let s = whole.stats;
    let lights = shading.lights().len() as u64;
    let ok = s.triangles_culled + s.triangles_rasterized == s.triangles
        && s.triangles_blinn + s.triangles_lambert == s.triangles_rasterized
        && s.triangles_clipped <= s.triangles_rasterized
        && u64::from(s.specular_evaluated) + u64::from(s.specular_skipped)
            == u64::from(s.pixels_shaded) * lights;
    if options.audit && s.specular_missed != Some(0) {
        return Err(format!(
            "the classifier audit found significant terms in triangles it calls Lambert: {s:?}"
        ));
    }
    if !ok {
        return Err(format!(
            "the counters do not add up ({lights} lights, mode {}): {s:?}",
            mode.name()
        ));
    }
    Ok(Some(u64::from(s.pixels_shaded)))
}

// ---------------------------------------------------------------- convert

/// How many meshes one `convert` run compiles (compiling is the slow part).
const CONVERT_CASES: usize = 4;

/// Converts a sample of random OBJ files, writes them where the
/// `convert-check` crate `include!`s them (`GLISTEN_FUZZ_CASES`), and runs
/// it: it compiles only if every generated source does (each mesh is
/// validated at compile time), and it renders each included mesh and the
/// OBJ file through the simulator and fails on any difference.
fn convert_sample(options: &Options) -> Result<String, String> {
    let start = Instant::now();
    let corpus = load_corpus()?;
    let root = fuzz_dir().join("..");
    let dir = root.join("target/fuzz-convert");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let mut k = 0u64;
    let mut written = 0;
    while written < CONVERT_CASES {
        let mut rng = Rng::new(options.seed ^ k.wrapping_mul(0x9E37_79B9));
        k += 1;
        let obj = if rng.chance(30) {
            rng.pick(&corpus.files).clone()
        } else {
            generated_obj(&mut rng)
        };
        let Ok(loaded) = meshes::parse_obj(&obj, format!("case{written}.obj")) else {
            continue;
        };
        let obj_path = dir.join(format!("case{written}.obj"));
        std::fs::write(&obj_path, &obj).map_err(|e| e.to_string())?;
        // The same path the command line takes, from the file.
        let from_file = meshes::load_obj(&obj_path).map_err(|e| e.to_string())?;
        if from_file != loaded.mesh {
            return Err(format!(
                "{}: loading the file differs from parsing it",
                obj_path.display()
            ));
        }
        let source = glisten_sim::convert::rust_source(&from_file, &format!("case{written}.obj"));
        std::fs::write(dir.join(format!("case{written}.rs")), source).map_err(|e| e.to_string())?;
        written += 1;
    }
    check_converted(&root, &dir)?;
    Ok(format!(
        "{CONVERT_CASES} meshes converted, compiled and rendered like the simulator in {:.1} s, seed {}",
        start.elapsed().as_secs_f64(),
        options.seed
    ))
}

/// Builds and runs `fuzz/convert-check` on the cases in `dir`.
fn check_converted(root: &Path, dir: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args(["run", "--quiet", "-p", "glisten-fuzz-convert-check", "--"])
        .arg(dir)
        .current_dir(root)
        .env("GLISTEN_FUZZ_CASES", dir)
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "convert-check failed on the cases in {} ({status})",
            dir.display()
        ))
    }
}
