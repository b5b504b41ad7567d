//! `glisten-sim`: see the crate documentation of the `glisten_sim` library
//! and `glisten-sim --help`.
//!
//! Exit status: 0 on success, 2 for bad input (a bad option value, a missing
//! or invalid mesh file, an output that cannot be written), 1 for an internal
//! error. Every error is one line on standard error.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::error::ErrorKind;
use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use glisten::OutputColor;
use glisten::Viewport;
use glisten_sim::cli::{Cli, Command, ConvertArgs, DEFAULT_OUT, Format, RenderArgs};
use glisten_sim::run::{self, Outcome, RenderSettings, render_turntable_with_materials};
use glisten_sim::stage::Stage;
use glisten_sim::{Error, convert, meshes, output, report, scene};

/// Turntables of at least this many frames show a progress bar (when
/// standard error is a terminal).
const PROGRESS_MIN_FRAMES: u32 = 20;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    let result = match cli.command {
        Some(Command::Convert(args)) => run_convert(&args),
        None => match cli.render.format {
            Format::Rgb565 => run_render::<Rgb565>(&cli.render),
            Format::Rgb888 => run_render::<Rgb888>(&cli.render),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Prints help and version as clap does; any other clap error as one line
/// (see [`one_line`]), exit status 2.
fn usage_error(e: &clap::Error) -> ExitCode {
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    eprintln!("{}", one_line(&e.to_string()));
    ExitCode::from(2)
}

/// Clap's message as one line: its lines up to the usage, joined, so that a
/// list under "...:" (missing arguments, conflicting options, possible
/// values) and a tip stay in it.
fn one_line(text: &str) -> String {
    let mut line = String::new();
    for part in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if part.starts_with("Usage:") || part.starts_with("For more information") {
            break;
        }
        if line.is_empty() {
            line.push_str(part);
        } else if line.ends_with(':') {
            line.push(' ');
            line.push_str(part);
        } else if part.starts_with("tip:") {
            line.push_str(&format!(" ({part})"));
        } else if part.starts_with('[') {
            line.push(' ');
            line.push_str(part);
        } else {
            line.push_str(", ");
            line.push_str(part);
        }
    }
    if line.is_empty() {
        line.push_str("error: bad command line");
    }
    line
}

fn run_convert(args: &ConvertArgs) -> Result<(), Error> {
    let interrupts = output::Interrupts::install()?;
    let mut outputs = match &args.out {
        Some(out) => Some(output::Outputs::prepare(&[out], &[&args.input])?),
        None => None,
    };
    let loaded = meshes::load_obj_with_warnings(&args.input)?;
    warn(&loaded.warnings);
    let (mesh, materials) = (loaded.mesh, loaded.materials);
    let source_name = args.input.file_name().map_or_else(
        || args.input.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let source = convert::rust_source_with_materials(&mesh, &materials, &source_name);
    match outputs.take() {
        Some(mut outputs) => {
            outputs.write(0, source.as_bytes())?;
            if let Some(code) = interrupts.received() {
                return Err(Error::Interrupted(code));
            }
            for out in outputs.commit()? {
                eprintln!(
                    "wrote {} ({} vertices, {} triangles{})",
                    out.display(),
                    mesh.positions.len(),
                    mesh.triangles.len(),
                    match materials.len() {
                        0 => String::new(),
                        n => format!(", {n} materials"),
                    }
                );
            }
            Ok(())
        }
        None => std::io::stdout()
            .write_all(source.as_bytes())
            .map_err(|e| Error::input(format!("cannot write to standard output: {e}"))),
    }
}

/// Warns that the material options leave a file's own materials as they
/// are: they set the demo material, which only the faces without a
/// material take.
fn warn_overrides(args: &RenderArgs, loaded: &meshes::Loaded) {
    let given: Vec<&str> = [
        ("--color", args.color.is_some()),
        ("--ka", args.ka.is_some()),
        ("--kd", args.kd.is_some()),
        ("--ks", args.ks.is_some()),
        ("--shininess", args.shininess.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, given)| given.then_some(name))
    .collect();
    if !given.is_empty() && loaded.materials.iter().any(|m| m.material.is_some()) {
        eprintln!(
            "warning: {} set the demo material only; {}'s faces with a material of its own keep it",
            given.join(", "),
            loaded.mesh.name
        );
    }
}

/// Prints the loader's warnings, one line each.
fn warn(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

/// The image format `--out` must name: PNG, the only one written.
fn check_png_name(out: &std::path::Path) -> Result<(), Error> {
    match out.extension() {
        Some(ext) if ext.eq_ignore_ascii_case("png") => Ok(()),
        _ => Err(Error::input(format!(
            "--out {}: the image is written as PNG, so the name must end in .png",
            out.display()
        ))),
    }
}

fn run_render<C>(args: &RenderArgs) -> Result<(), Error>
where
    C: OutputColor + RgbColor + Into<Rgb888> + From<Rgb888>,
{
    if let Some(scene) = &args.scene {
        return run_scene::<C>(args, scene);
    }
    let stage = Stage::from_args(args)?;
    if args.window {
        let loaded = meshes::load_with_warnings(&args.mesh)?;
        warn(&loaded.warnings);
        warn_overrides(args, &loaded);
        let owned = loaded.mesh;
        let mesh = meshes::core_mesh(&owned)?;
        let subject =
            glisten_sim::live::Subject::<C>::mesh(mesh, &loaded.materials, &stage, args.band)?;
        return show(subject, args);
    }
    let interrupts = output::Interrupts::install()?;

    // Every destination is checked before the mesh is loaded or anything
    // rendered; nothing is written until every file is encoded.
    let (destinations, diff) = destinations(args)?;
    let destinations: Vec<&std::path::Path> = destinations.iter().map(PathBuf::as_path).collect();
    let input = meshes::input_path(&args.mesh);
    let inputs: Vec<&std::path::Path> = input.as_deref().into_iter().collect();
    let outputs = output::Outputs::prepare(&destinations, &inputs)?;

    let loaded = meshes::load_with_warnings(&args.mesh)?;
    if let Some(code) = interrupts.received() {
        return Err(Error::Interrupted(code));
    }
    warn(&loaded.warnings);
    warn_overrides(args, &loaded);
    let owned = loaded.mesh;
    let materials = loaded.materials;
    let mesh = meshes::core_mesh(&owned)?;
    let settings = RenderSettings {
        mode: args.mode,
        band: args.band,
        compare: args.compare,
    };
    let show_progress = stage.frames >= PROGRESS_MIN_FRAMES && std::io::stderr().is_terminal();
    let start = Instant::now();
    let outcome =
        render_turntable_with_materials::<C>(mesh, &materials, &stage, settings, |done| {
            // No temporary file exists yet: an interrupt can end the process.
            if let Some(code) = interrupts.received() {
                eprintln!("error: {}", Error::Interrupted(code));
                std::process::exit(i32::from(code));
            }
            if show_progress {
                progress(done, stage.frames);
            }
        })?;
    let elapsed = start.elapsed();

    let written = write_results(outputs, &outcome, args, diff, &interrupts)?;

    let lights = stage.lighting.lights().len();
    let shininess = match materials.len() {
        0 => format!("n = {}", stage.material.shininess),
        n => format!("{n} materials"),
    };
    let text = format!(
        "{}: {} vertices, {} triangles; {}x{} {}, {}, {} light{}, {}, {} frame{}{}\n",
        owned.name,
        mesh.vertex_count(),
        mesh.triangle_count(),
        stage.viewport.width(),
        stage.viewport.height(),
        args.format.name(),
        args.mode.name(),
        lights,
        plural(lights),
        shininess,
        stage.frames,
        plural(stage.frames as usize),
        bands_note(args.band),
    );
    print_report(
        text,
        &outcome,
        lights,
        elapsed,
        stage.frames,
        args.compare,
        &written,
    );
    Ok(())
}

/// Writes the image, the difference image (when `diff`) and the stats JSON
/// (with `--stats-json`) of `outcome` through `outputs`, in the order they
/// were prepared, and commits them: the paths written.
fn write_results<C>(
    mut outputs: output::Outputs,
    outcome: &Outcome<C>,
    args: &RenderArgs,
    diff: bool,
    interrupts: &output::Interrupts,
) -> Result<Vec<PathBuf>, Error>
where
    C: OutputColor + RgbColor + Into<Rgb888>,
{
    let check = |interrupts: &output::Interrupts| match interrupts.received() {
        Some(code) => Err(Error::Interrupted(code)),
        None => Ok(()),
    };
    let mut index = 0;
    outputs.write(index, &output::png_bytes(&outcome.image, args.scale)?)?;
    check(interrupts)?;
    if diff && let Some(diff) = &outcome.diff {
        index += 1;
        outputs.write(index, &output::png_bytes(diff, args.scale)?)?;
        check(interrupts)?;
    }
    if args.stats_json.is_some() {
        index += 1;
        let json = report::json(&outcome.totals, outcome.comparison.as_ref());
        outputs.write(index, json.as_bytes())?;
        check(interrupts)?;
    }
    outputs.commit()
}

/// The plural ending of a count in the report's heading.
fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// The heading's note of the band height, if one was given.
fn bands_note(band: Option<u16>) -> String {
    band.map_or(String::new(), |b| format!(", bands of {b} rows"))
}

/// Prints the report: its `heading` line, the counter table, the time per
/// frame and the files written.
fn print_report<C: OutputColor>(
    heading: String,
    outcome: &Outcome<C>,
    lights: usize,
    elapsed: std::time::Duration,
    frames: u32,
    compare: bool,
    written: &[PathBuf],
) {
    let mut text = heading;
    text.push_str(&report::table(
        &outcome.totals,
        outcome.comparison.as_ref(),
        lights,
    ));
    let frames = if compare { 2 * frames } else { frames };
    text.push_str(&format!(
        "time: {:.2} ms per frame ({} frame{} rendered{})\n",
        elapsed.as_secs_f64() * 1000.0 / f64::from(frames),
        frames,
        if frames == 1 { "" } else { "s" },
        if compare {
            ", half of them in blinn mode"
        } else {
            ""
        },
    ));
    for path in written {
        text.push_str(&format!("wrote {}\n", path.display()));
    }
    // The files are written: a closed standard output (`| head`) is no error.
    let _ = std::io::stdout().write_all(text.as_bytes());
}

/// The destinations of a render: `--out` (or the default), the difference
/// image with `--compare --out`, and `--stats-json`, in that order; and
/// whether the difference image is among them.
fn destinations(args: &RenderArgs) -> Result<(Vec<PathBuf>, bool), Error> {
    let out: PathBuf = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_OUT));
    check_png_name(&out)?;
    let diff_out = (args.compare && args.out.is_some()).then(|| output::diff_path(&out));
    let diff = diff_out.is_some();
    let mut all = vec![out];
    all.extend(diff_out);
    all.extend(args.stats_json.clone());
    Ok((all, diff))
}

/// Renders the scene `--scene` names (see `glisten_sim::scene`).
fn run_scene<C>(args: &RenderArgs, name: &str) -> Result<(), Error>
where
    C: OutputColor + RgbColor + Into<Rgb888> + From<Rgb888>,
{
    let (w, h) = args.size;
    let viewport = Viewport::new(w, h)
        .ok_or_else(|| Error::input(format!("--size {w}x{h} is out of range")))?;
    if args.window {
        let spec = scene::load(name)?;
        let (loaded, warnings) = spec.load_meshes()?;
        warn(&warnings);
        let renderer = scene::SceneRenderer::<C>::new(&spec, &loaded, viewport, args.band)?;
        return show(glisten_sim::live::Subject::Scene(renderer), args);
    }
    let interrupts = output::Interrupts::install()?;
    let spec = scene::load(name)?;

    // Every destination is checked against the other files and the inputs
    // (the scene file and its meshes) before anything is rendered.
    let (destinations, diff) = destinations(args)?;
    let destinations: Vec<&std::path::Path> = destinations.iter().map(PathBuf::as_path).collect();
    let scene_file = scene::input_path(name);
    let mut inputs: Vec<&std::path::Path> = scene_file.as_deref().into_iter().collect();
    inputs.extend(spec.mesh_files());
    let outputs = output::Outputs::prepare(&destinations, &inputs)?;

    let (loaded, warnings) = spec.load_meshes()?;
    if let Some(code) = interrupts.received() {
        return Err(Error::Interrupted(code));
    }
    warn(&warnings);
    let mut renderer = scene::SceneRenderer::<C>::new(&spec, &loaded, viewport, args.band)?;
    let settings = RenderSettings {
        mode: args.mode,
        band: args.band,
        compare: args.compare,
    };
    let frames = args.frames;
    let show_progress = frames >= PROGRESS_MIN_FRAMES && std::io::stderr().is_terminal();
    let start = Instant::now();
    let outcome = run::render_frames(
        renderer.new_display(),
        frames,
        settings,
        |frame, mode, display| renderer.render(frame, frames, mode, display),
        |done| {
            if let Some(code) = interrupts.received() {
                eprintln!("error: {}", Error::Interrupted(code));
                std::process::exit(i32::from(code));
            }
            if show_progress {
                progress(done, frames);
            }
        },
    )?;
    let elapsed = start.elapsed();
    let written = write_results(outputs, &outcome, args, diff, &interrupts)?;

    let (vertices, triangles) = renderer.size();
    let (objects, lights, materials) = (
        renderer.object_count(),
        renderer.light_count(),
        renderer.material_count(),
    );
    let text = format!(
        "{}: {objects} object{}, {vertices} vertices, {triangles} triangles; {w}x{h} {}, {}, \
         {lights} light{}, {materials} material{}, {frames} frame{}{}\n",
        spec.name,
        plural(objects),
        args.format.name(),
        args.mode.name(),
        plural(lights),
        plural(materials),
        plural(frames as usize),
        bands_note(args.band),
    );
    print_report(
        text,
        &outcome,
        lights,
        elapsed,
        frames,
        args.compare,
        &written,
    );
    Ok(())
}

/// Shows `subject` in the live window (`--window`), or says that the
/// `window` feature is needed.
fn show<C>(subject: glisten_sim::live::Subject<'_, C>, args: &RenderArgs) -> Result<(), Error>
where
    C: OutputColor + RgbColor + Into<Rgb888> + From<Rgb888>,
{
    #[cfg(feature = "window")]
    return glisten_sim::window::run::<C>(subject, args);
    #[cfg(not(feature = "window"))]
    {
        let _ = (subject, args);
        Err(Error::input(
            "--window needs the `window` feature: cargo run --release -p glisten-sim --features window -- --window (needs libsdl2-dev)",
        ))
    }
}

/// A one-line progress bar on standard error.
fn progress(done: u32, total: u32) {
    const WIDTH: u32 = 40;
    let filled = (done * WIDTH / total.max(1)) as usize;
    let mut err = std::io::stderr();
    let _ = write!(
        err,
        "\r[{}{}] {done}/{total} frames",
        "#".repeat(filled),
        " ".repeat(WIDTH as usize - filled)
    );
    if done == total {
        let _ = writeln!(err);
    }
    let _ = err.flush();
}
