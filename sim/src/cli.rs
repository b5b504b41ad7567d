//! The command line. Scripts use these names: keep them.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use glisten::ShadingMode;
use glisten::transform::MAX_VIEWPORT;

/// The default output file of a render.
pub const DEFAULT_OUT: &str = "glisten.png";

/// Most lights `--light` can give (the core's `MAX_LIGHTS`).
pub const MAX_LIGHTS: usize = glisten::shade::MAX_LIGHTS;

/// Renders a mesh with glisten's fixed-point Phong shading, headless to a
/// PNG (the default) or in a live window, and prints the renderer's counters.
#[derive(Debug, Parser)]
#[command(name = "glisten-sim", version, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// A subcommand; without one, render.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// What to render and how.
    #[command(flatten)]
    pub render: RenderArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Write an OBJ file's mesh (fitted to the unit sphere, with normals,
    /// quantised to the core's formats) as Rust `const` data for firmware.
    Convert(ConvertArgs),
}

/// Options of `convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The OBJ file.
    #[arg(value_name = "FILE.obj")]
    pub input: PathBuf,
    /// Where to write the Rust source (default: standard output).
    #[arg(long, value_name = "FILE.rs")]
    pub out: Option<PathBuf>,
}

/// Output colour format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// 16-bit RGB565 (5/6/5 bits per channel), as on most SPI displays.
    Rgb565,
    /// 24-bit RGB888.
    Rgb888,
}

impl Format {
    /// The lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rgb565 => "rgb565",
            Self::Rgb888 => "rgb888",
        }
    }
}

/// The options of a render (no subcommand).
#[derive(Clone, Debug, Args)]
pub struct RenderArgs {
    /// Built-in mesh (teapot, sphere, icosphere, torus), optionally with a
    /// resolution (teapot:6, sphere:12x6, icosphere:8, torus:48x24), or a
    /// path to an OBJ file.
    #[arg(long, value_name = "NAME|FILE", default_value = "teapot")]
    pub mesh: String,
    /// Shading mode: blinn, lambert, cutoff, adaptive or paper.
    #[arg(long, value_name = "MODE", default_value = "adaptive", value_parser = parse_mode)]
    pub mode: ShadingMode,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "240x240", value_parser = parse_size, allow_hyphen_values = true)]
    pub size: (u16, u16),
    /// Output colour format.
    #[arg(long, value_enum, default_value_t = Format::Rgb565)]
    pub format: Format,
    /// Render in bands of H rows (default: the whole frame at once).
    #[arg(long, value_name = "H", value_parser = parse_band, allow_hyphen_values = true)]
    pub band: Option<u16>,
    /// Material shininess n (1..=2048; default 64).
    #[arg(long, value_name = "N", value_parser = parse_shininess, allow_hyphen_values = true)]
    pub shininess: Option<u16>,
    /// Material specular coefficient ks.
    #[arg(long, value_name = "F", value_parser = parse_finite, allow_hyphen_values = true)]
    pub ks: Option<f32>,
    /// Material diffuse coefficient kd.
    #[arg(long, value_name = "F", value_parser = parse_finite, allow_hyphen_values = true)]
    pub kd: Option<f32>,
    /// Material ambient coefficient ka.
    #[arg(long, value_name = "F", value_parser = parse_finite, allow_hyphen_values = true)]
    pub ka: Option<f32>,
    /// Material colour, linear RGB, each channel in 0..=1.
    #[arg(long, value_name = "R,G,B", value_parser = parse_triple, allow_hyphen_values = true)]
    pub color: Option<[f32; 3]>,
    /// Direction towards a light (x right, y up, z towards the viewer);
    /// repeat for up to 4 lights. Default: the demo light, from the upper
    /// left, in front.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_triple, allow_hyphen_values = true)]
    pub light: Vec<[f32; 3]>,
    /// Intensity of every light (1.0 = full scale).
    #[arg(long, value_name = "F", value_parser = parse_finite, allow_hyphen_values = true)]
    pub light_intensity: Option<f32>,
    /// Yaw of the model (degrees, about the vertical axis), or where the
    /// turntable starts.
    #[arg(long, value_name = "DEG", default_value_t = 0.0, value_parser = parse_finite_f64, allow_hyphen_values = true)]
    pub yaw: f64,
    /// Tilt of the turntable towards the camera (degrees; default 15).
    #[arg(long, value_name = "DEG", value_parser = parse_finite_f64, allow_hyphen_values = true)]
    pub pitch: Option<f64>,
    /// Camera distance from the model's centre; the model is fitted to the
    /// unit sphere (default 3.3).
    #[arg(long, value_name = "D", value_parser = parse_finite, allow_hyphen_values = true)]
    pub distance: Option<f32>,
    /// Render a turntable of N frames over 360 degrees of yaw; the counters
    /// are summed over the frames.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = parse_frames, allow_hyphen_values = true)]
    pub frames: u32,
    /// PNG of the last frame (default: glisten.png).
    #[arg(long, value_name = "FILE.png")]
    pub out: Option<PathBuf>,
    /// Enlarge the PNG K times (1..=16).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = parse_scale, allow_hyphen_values = true)]
    pub scale: u32,
    /// Write the counters, summed over the frames, as a JSON object.
    #[arg(long, value_name = "FILE")]
    pub stats_json: Option<PathBuf>,
    /// Also render every frame in blinn mode and report the largest channel
    /// difference; with --out, also write FILE.diff.png.
    #[arg(long)]
    pub compare: bool,
    /// Show a live window instead (needs the `window` cargo feature); see
    /// --help for the keys.
    #[arg(long_help = crate::live::window_help())]
    #[arg(long, conflicts_with_all = ["out", "stats_json", "compare", "frames", "scale"])]
    pub window: bool,
}

fn parse_mode(s: &str) -> Result<ShadingMode, String> {
    ShadingMode::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = ShadingMode::ALL.iter().map(|m| m.name()).collect();
        format!("expected one of {}", names.join(", "))
    })
}

fn parse_size(s: &str) -> Result<(u16, u16), String> {
    let bad = || format!("expected WxH with each side in 1..={MAX_VIEWPORT}, e.g. 240x240");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let side = |t: &str| {
        t.trim()
            .parse::<u16>()
            .ok()
            .filter(|v| (1..=MAX_VIEWPORT).contains(v))
    };
    match (side(w), side(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(bad()),
    }
}

/// A whole number in `min..=max`; `what` says what it counts.
fn parse_whole(s: &str, min: u64, max: u64, what: &str) -> Result<u64, String> {
    let bad = || {
        if max == u64::from(u32::MAX) || max == u64::from(u16::MAX) {
            format!("expected a whole number of {what}, at least {min}")
        } else {
            format!("expected a whole number of {what} in {min}..={max}")
        }
    };
    let v: u64 = s.trim().parse().map_err(|_| bad())?;
    if (min..=max).contains(&v) {
        Ok(v)
    } else {
        Err(bad())
    }
}

fn parse_band(s: &str) -> Result<u16, String> {
    parse_whole(s, 1, u16::MAX.into(), "rows").map(|v| v as u16)
}

fn parse_frames(s: &str) -> Result<u32, String> {
    parse_whole(s, 1, u32::MAX.into(), "frames").map(|v| v as u32)
}

fn parse_scale(s: &str) -> Result<u32, String> {
    parse_whole(s, 1, 16, "times").map(|v| v as u32)
}

fn parse_shininess(s: &str) -> Result<u16, String> {
    let max = glisten::math::pow::MAX_SHININESS;
    parse_whole(s, 1, max.into(), "")
        .map(|v| v as u16)
        .map_err(|_| format!("shininess must be within 1..={max} (a whole number)"))
}

fn parse_finite(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err("expected a finite number".into()),
    }
}

fn parse_finite_f64(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err("expected a finite number".into()),
    }
}

fn parse_triple(s: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || String::from("expected three finite numbers separated by commas, e.g. 1,0.5,0");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut v = [0.0; 3];
    for (out, part) in v.iter_mut().zip(parts) {
        *out = parse_finite(part).map_err(|_| bad())?;
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("240x240"), Ok((240, 240)));
        assert_eq!(parse_size("64X32"), Ok((64, 32)));
        for bad in ["", "240", "0x10", "10x0", "3000x10", "axb", "-1x5"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn triples() {
        assert_eq!(parse_triple("1,-0.5,2"), Ok([1.0, -0.5, 2.0]));
        for bad in ["1,2", "1,2,3,4", "1,nan,2", "1,inf,0", "a,b,c"] {
            assert!(parse_triple(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn modes() {
        assert_eq!(parse_mode("paper"), Ok(ShadingMode::Paper));
        assert!(parse_mode("phong").unwrap_err().contains("blinn, lambert"));
    }

    #[test]
    fn command_line_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
