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

use clap::Parser;
use clap::error::ErrorKind;
use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use glisten::OutputColor;
use glisten_sim::cli::{Cli, Command, ConvertArgs, DEFAULT_OUT, Format, RenderArgs};
use glisten_sim::run::{RenderSettings, render_turntable};
use glisten_sim::scene::SceneConfig;
use glisten_sim::{Error, convert, meshes, output, report};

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
/// (with clap's tip, if it has one), exit status 2.
fn usage_error(e: &clap::Error) -> ExitCode {
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    let text = e.to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let mut line = lines
        .next()
        .unwrap_or("error: bad command line")
        .to_string();
    if let Some(tip) = lines.find(|l| l.starts_with("tip:")) {
        line = format!("{line} ({tip})");
    }
    eprintln!("{line}");
    ExitCode::from(2)
}

fn run_convert(args: &ConvertArgs) -> Result<(), Error> {
    let mesh = meshes::load_obj(&args.input)?;
    let source_name = args.input.file_name().map_or_else(
        || args.input.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let source = convert::rust_source(&mesh, &source_name);
    match &args.out {
        Some(out) => {
            output::write_atomic(out, source.as_bytes())?;
            eprintln!(
                "wrote {} ({} vertices, {} triangles)",
                out.display(),
                mesh.positions.len(),
                mesh.triangles.len()
            );
            Ok(())
        }
        None => std::io::stdout()
            .write_all(source.as_bytes())
            .map_err(|e| Error::input(format!("cannot write to standard output: {e}"))),
    }
}

fn run_render<C>(args: &RenderArgs) -> Result<(), Error>
where
    C: OutputColor + RgbColor + Into<Rgb888> + From<Rgb888>,
{
    let scene = SceneConfig::from_args(args)?;
    let owned = meshes::load(&args.mesh)?;
    let mesh = owned.mesh()?;
    if args.window {
        #[cfg(feature = "window")]
        return glisten_sim::window::run::<C>(mesh, &scene, args);
        #[cfg(not(feature = "window"))]
        return Err(Error::input(
            "--window needs the `window` feature: cargo run --release -p glisten-sim --features window -- --window (needs libsdl2-dev)",
        ));
    }
    let settings = RenderSettings {
        mode: args.mode,
        band: args.band,
        compare: args.compare,
    };
    let show_progress = scene.frames >= PROGRESS_MIN_FRAMES && std::io::stderr().is_terminal();
    let start = Instant::now();
    let outcome = render_turntable::<C>(mesh, &scene, settings, |done| {
        if show_progress {
            progress(done, scene.frames);
        }
    })?;
    let elapsed = start.elapsed();

    let out: PathBuf = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_OUT));
    output::save_png(&outcome.image, args.scale, &out)?;
    let mut written = vec![out.clone()];
    if let (Some(diff), Some(_)) = (&outcome.diff, &args.out) {
        let path = output::diff_path(&out);
        output::save_png(diff, args.scale, &path)?;
        written.push(path);
    }
    if let Some(path) = &args.stats_json {
        let json = report::json(&outcome.totals, outcome.comparison.as_ref());
        output::write_atomic(path, json.as_bytes())?;
        written.push(path.clone());
    }

    let lights = scene.lighting.lights().len();
    let mut text = format!(
        "{}: {} vertices, {} triangles; {}x{} {}, {}, {} light{}, n = {}, {} frame{}{}\n",
        owned.name,
        mesh.vertex_count(),
        mesh.triangle_count(),
        scene.viewport.width(),
        scene.viewport.height(),
        args.format.name(),
        args.mode.name(),
        lights,
        if lights == 1 { "" } else { "s" },
        scene.material.shininess,
        scene.frames,
        if scene.frames == 1 { "" } else { "s" },
        args.band
            .map_or(String::new(), |b| format!(", bands of {b} rows")),
    );
    text.push_str(&report::table(
        &outcome.totals,
        outcome.comparison.as_ref(),
        lights,
    ));
    let frames = if args.compare {
        2 * scene.frames
    } else {
        scene.frames
    };
    text.push_str(&format!(
        "time: {:.2} ms per frame ({} frame{} rendered{})\n",
        elapsed.as_secs_f64() * 1000.0 / f64::from(frames),
        frames,
        if frames == 1 { "" } else { "s" },
        if args.compare {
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
    Ok(())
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
