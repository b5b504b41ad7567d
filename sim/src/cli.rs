//! The command line. Scripts use these names: keep them.
//!
//! Built with clap's builder API (no derive macro, so no proc-macro stack to
//! compile): [`command`] declares every option, [`Cli::from_matches`] turns
//! clap's matches into the typed options the rest of the simulator uses.

use std::ffi::OsString;
use std::path::PathBuf;

use clap::builder::PossibleValue;
use clap::{Arg, ArgAction, ArgMatches, ValueEnum, value_parser};
use glisten::ShadingMode;
use glisten::transform::MAX_VIEWPORT;

/// The default output file of a render.
pub const DEFAULT_OUT: &str = "glisten.png";

/// Most lights `--light` can give (the core's `MAX_LIGHTS`).
pub const MAX_LIGHTS: usize = glisten::shade::MAX_LIGHTS;

/// The parsed command line: a subcommand, or the options of a render.
#[derive(Debug)]
pub struct Cli {
    /// A subcommand; without one, render.
    pub command: Option<Command>,
    /// What to render and how.
    pub render: RenderArgs,
}

/// Subcommands.
#[derive(Debug)]
pub enum Command {
    /// `convert`: write an OBJ file's mesh as Rust `const` data.
    Convert(ConvertArgs),
}

/// Options of `convert`.
#[derive(Debug)]
pub struct ConvertArgs {
    /// The OBJ file.
    pub input: PathBuf,
    /// Where to write the Rust source (default: standard output).
    pub out: Option<PathBuf>,
}

/// Output colour format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

impl ValueEnum for Format {
    fn value_variants<'a>() -> &'a [Self] {
        &[Self::Rgb565, Self::Rgb888]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()).help(match self {
            Self::Rgb565 => "16-bit RGB565 (5/6/5 bits per channel), as on most SPI displays",
            Self::Rgb888 => "24-bit RGB888",
        }))
    }
}

/// The options of a render (no subcommand).
#[derive(Clone, Debug)]
pub struct RenderArgs {
    /// `--mesh`: a built-in mesh, with an optional resolution, or an OBJ
    /// file.
    pub mesh: String,
    /// `--mode`.
    pub mode: ShadingMode,
    /// `--size`: width and height in pixels.
    pub size: (u16, u16),
    /// `--format`.
    pub format: Format,
    /// `--band`: rows per band; `None` for the whole frame at once.
    pub band: Option<u16>,
    /// `--shininess`.
    pub shininess: Option<u16>,
    /// `--ks`.
    pub ks: Option<f32>,
    /// `--kd`.
    pub kd: Option<f32>,
    /// `--ka`.
    pub ka: Option<f32>,
    /// `--color`: linear RGB.
    pub color: Option<[f32; 3]>,
    /// `--light`, repeated: directions towards the lights.
    pub light: Vec<[f32; 3]>,
    /// `--light-intensity`.
    pub light_intensity: Option<f32>,
    /// `--yaw`, degrees.
    pub yaw: f64,
    /// `--pitch`, degrees.
    pub pitch: Option<f64>,
    /// `--distance`.
    pub distance: Option<f32>,
    /// `--frames`.
    pub frames: u32,
    /// `--out`.
    pub out: Option<PathBuf>,
    /// `--scale`.
    pub scale: u32,
    /// `--stats-json`.
    pub stats_json: Option<PathBuf>,
    /// `--compare`.
    pub compare: bool,
    /// `--window`.
    pub window: bool,
    /// `--scene`: a scene file or a built-in scene's name.
    pub scene: Option<String>,
}

/// The whole command line: the render options, and the `convert`
/// subcommand. Every option's help is here.
pub fn command() -> clap::Command {
    // A valued option `--NAME VALUE` (its id is NAME) with its help; values
    // may start with a hyphen (negative numbers) unless told otherwise.
    let valued = |name: &'static str, value_name: &'static str, help: &'static str| {
        Arg::new(name)
            .long(name)
            .value_name(value_name)
            .help(help)
            .allow_hyphen_values(true)
    };
    let convert = clap::Command::new("convert")
        .about(
            "Write an OBJ file's mesh (fitted to the unit sphere, with normals, quantised to \
             the core's formats) as Rust `const` data for firmware",
        )
        .arg(
            Arg::new("input")
                .value_name("FILE.obj")
                .help("The OBJ file")
                .required(true)
                .value_parser(value_parser!(PathBuf)),
        )
        .arg(
            Arg::new("out")
                .long("out")
                .value_name("FILE.rs")
                .help("Where to write the Rust source (default: standard output)")
                .value_parser(value_parser!(PathBuf)),
        );
    clap::Command::new("glisten-sim")
        .version(env!("CARGO_PKG_VERSION"))
        .about(
            "Renders a mesh with glisten's fixed-point Phong shading, headless to a PNG (the \
             default) or in a live window, and prints the renderer's counters",
        )
        .args_conflicts_with_subcommands(true)
        .subcommand(convert)
        .arg(
            valued(
                "mesh",
                "NAME|FILE",
                "Built-in mesh (teapot, sphere, icosphere, torus, grid), optionally with a resolution \
                 (teapot:6, sphere:12x6, icosphere:8, torus:48x24, grid:8), or a path to an OBJ file",
            )
            .allow_hyphen_values(false)
            .default_value("teapot"),
        )
        .arg(
            valued(
                "scene",
                "FILE.toml|NAME",
                "Render a scene instead: a scene file (TOML: objects with their own pose and \
                 material, a camera, lights; see the README) or a built-in scene (floor, gems); with --window, shown live",
            )
            .allow_hyphen_values(false)
            .conflicts_with_all([
                "mesh",
                "light",
                "light-intensity",
                "yaw",
                "pitch",
                "distance",
                "color",
                "ka",
                "kd",
                "ks",
                "shininess",
            ]),
        )
        .arg(
            valued(
                "mode",
                "MODE",
                "Shading mode: blinn, lambert, cutoff, adaptive or paper",
            )
            .allow_hyphen_values(false)
            .default_value("adaptive")
            .value_parser(parse_mode),
        )
        .arg(
            valued("size", "WxH", "Image size in pixels")
                .default_value("240x240")
                .value_parser(parse_size),
        )
        .arg(
            Arg::new("format")
                .long("format")
                .value_name("FORMAT")
                .help("Output colour format")
                .default_value(Format::Rgb565.name())
                .value_parser(value_parser!(Format)),
        )
        .arg(
            valued(
                "band",
                "H",
                "Render in bands of H rows (default: the whole frame at once)",
            )
            .value_parser(parse_band),
        )
        .arg(
            valued(
                "shininess",
                "N",
                "Material shininess n (1..=2048; default 64)",
            )
            .value_parser(parse_shininess),
        )
        .arg(valued("ks", "F", "Material specular coefficient ks").value_parser(parse_finite))
        .arg(valued("kd", "F", "Material diffuse coefficient kd").value_parser(parse_finite))
        .arg(valued("ka", "F", "Material ambient coefficient ka").value_parser(parse_finite))
        .arg(
            valued(
                "color",
                "R,G,B",
                "Material colour, linear RGB, each channel in 0..=1",
            )
            .value_parser(parse_triple),
        )
        .arg(
            valued(
                "light",
                "X,Y,Z",
                "Direction towards a light (x right, y up, z towards the viewer); repeat for up \
                 to 4 lights. Default: the demo light, from the upper left, in front",
            )
            .action(ArgAction::Append)
            .value_parser(parse_triple),
        )
        .arg(
            valued(
                "light-intensity",
                "F",
                "Intensity of every light (1.0 = full scale)",
            )
            .value_parser(parse_finite),
        )
        .arg(
            valued(
                "yaw",
                "DEG",
                "Yaw of the model (degrees, about the vertical axis), or where the turntable \
                 starts",
            )
            .default_value("0")
            .value_parser(parse_finite_f64),
        )
        .arg(
            valued(
                "pitch",
                "DEG",
                "Tilt of the turntable towards the camera (degrees; default 15)",
            )
            .value_parser(parse_finite_f64),
        )
        .arg(
            valued(
                "distance",
                "D",
                "Camera distance from the model's centre; the model is fitted to the unit sphere \
                 (default 3.3)",
            )
            .value_parser(parse_finite),
        )
        .arg(
            valued(
                "frames",
                "N",
                "Render a turntable of N frames over 360 degrees of yaw (with --scene, the camera \
                 orbits its target); the counters are summed over the frames",
            )
            .default_value("1")
            .value_parser(parse_frames),
        )
        .arg(
            valued(
                "out",
                "FILE.png",
                "PNG of the last frame (default: glisten.png)",
            )
            .allow_hyphen_values(false)
            .value_parser(value_parser!(PathBuf)),
        )
        .arg(
            valued("scale", "K", "Enlarge the PNG K times (1..=16)")
                .default_value("1")
                .value_parser(parse_scale),
        )
        .arg(
            valued(
                "stats-json",
                "FILE",
                "Write the counters, summed over the frames, as a JSON object",
            )
            .allow_hyphen_values(false)
            .value_parser(value_parser!(PathBuf)),
        )
        .arg(
            Arg::new("compare")
                .long("compare")
                .action(ArgAction::SetTrue)
                .help(
                    "Also render every frame in blinn mode and report the largest channel \
                     difference; with --out, also write FILE.diff.png",
                ),
        )
        .arg(
            Arg::new("window")
                .long("window")
                .action(ArgAction::SetTrue)
                .help(
                    "Show a live window instead (needs the `window` cargo feature); see --help \
                     for the keys",
                )
                .long_help(crate::live::window_help())
                .conflicts_with_all(["out", "stats-json", "compare", "frames", "scale"]),
        )
}

impl Cli {
    /// Parses the process's arguments.
    pub fn try_parse() -> Result<Self, clap::Error> {
        Self::try_parse_from(std::env::args_os())
    }

    /// Parses `args` (the first is the program name).
    pub fn try_parse_from<I, T>(args: I) -> Result<Self, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<OsString> + Clone,
    {
        command()
            .try_get_matches_from(args)
            .map(|m| Self::from_matches(&m))
    }

    /// The typed options of matches of [`command`].
    pub fn from_matches(m: &ArgMatches) -> Self {
        let command = match m.subcommand() {
            Some(("convert", c)) => Some(Command::Convert(ConvertArgs {
                input: one(c, "input"),
                out: c.get_one("out").cloned(),
            })),
            _ => None,
        };
        let render = RenderArgs {
            mesh: one(m, "mesh"),
            mode: one(m, "mode"),
            size: one(m, "size"),
            format: one(m, "format"),
            band: m.get_one("band").copied(),
            shininess: m.get_one("shininess").copied(),
            ks: m.get_one("ks").copied(),
            kd: m.get_one("kd").copied(),
            ka: m.get_one("ka").copied(),
            color: m.get_one("color").copied(),
            light: m
                .get_many("light")
                .map(|v| v.copied().collect())
                .unwrap_or_default(),
            light_intensity: m.get_one("light-intensity").copied(),
            yaw: one(m, "yaw"),
            pitch: m.get_one("pitch").copied(),
            distance: m.get_one("distance").copied(),
            frames: one(m, "frames"),
            out: m.get_one("out").cloned(),
            scale: one(m, "scale"),
            stats_json: m.get_one("stats-json").cloned(),
            compare: m.get_flag("compare"),
            window: m.get_flag("window"),
            scene: m.get_one("scene").cloned(),
        };
        Self { command, render }
    }
}

/// The value of an option that has a default (or is required).
fn one<T: Clone + Send + Sync + 'static>(m: &ArgMatches, id: &str) -> T {
    m.get_one::<T>(id)
        .cloned()
        .unwrap_or_else(|| panic!("--{id} has a default"))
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
        command().debug_assert();
    }
}
