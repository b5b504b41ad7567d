//! Scene files (`--scene FILE.toml`): several objects, each a mesh with its
//! own pose and material, a camera that looks at a target, and the lights,
//! rendered in one frame through the core's `render_objects`.
//!
//! A scene file is parsed into a [`toml::Table`] and checked by hand against
//! the format below, so every bad value, unknown key and missing file is
//! one line that names the key (`scene.toml: objects[1].material.ks: ...`).
//! What the file says is kept as the simulator's own description,
//! [`SceneSpec`]; [`SceneSpec::lighting`] (the lights and the viewer, in
//! view space for each frame's camera) and [`SceneRenderer::render`] (the
//! objects' poses) are where it is mapped to the core.
//!
//! ```toml
//! background = [0, 0, 0]            # 0..=255 per channel (default black)
//! ambient = [0.2, 0.2, 0.2]         # 0..=16 per channel (default 0.3 each)
//!
//! [camera]                          # every key has a default
//! position = [0.0, 0.8, 2.5]        # default [0, 0, 3.3]
//! target = [0.0, 0.0, 0.0]          # default the origin
//! fov_y = 45.0                      # degrees, vertical, 1..=170 (default 40)
//! near = 0.1                        # at least 1/256 (default 0.1)
//! far = 20.0                        # above near, at most 32767 and 4096 near (default 20)
//! viewer = "infinite"               # or "local": V and H per pixel
//!
//! [[lights]]                        # at most 4; none: the demo light
//! type = "directional"
//! direction = [-1.0, 1.0, 1.0]      # towards the light, in world space
//! intensity = [1.0, 1.0, 1.0]       # 0..=16 per channel (default white)
//!
//! [[lights]]
//! type = "point"
//! position = [1.0, 2.0, 1.0]        # world space, within 4096 of the camera
//! intensity = [1.0, 1.0, 1.0]
//! attenuation = [1.0, 0.0, 0.1]     # 1 / (a + b d + c d^2), default [1, 0, 0];
//!                                   # a > 0, b, c >= 0, intensity / a <= 16
//!
//! [[lights]]
//! type = "spot"
//! position = [0.0, 2.0, 0.0]
//! direction = [0.0, -1.0, 0.0]      # where the spot points
//! inner = 20.0                      # degrees from the axis: full intensity inside
//! outer = 30.0                      # degrees: zero outside; 0 <= inner <= outer <= 90
//! intensity = [1.0, 1.0, 1.0]
//! attenuation = [1.0, 0.0, 0.0]
//!
//! [[objects]]                       # 1 to 8 (an OBJ file's materials count one each)
//! mesh = "teapot"                   # a built-in name as for --mesh, or an OBJ path relative to the scene file
//! fit = true                        # centre and scale to the unit sphere first (default true;
//!                                   # an OBJ file is read fitted, as --mesh reads it)
//! position = [0.0, 0.0, 0.0]
//! rotation = [0.0, 30.0, 0.0]       # degrees about x, then y, then z
//! scale = 1.0
//! material = { color = [0.85, 0.22, 0.15], ka = 0.12, kd = 0.75, ks = 0.6, shininess = 64 }
//! # without `material`: the OBJ's own materials, else the demo plastic;
//! # a key left out of `material` is the demo plastic's
//! ```
//!
//! World space is right-handed with +y up. The camera looks from `position`
//! at `target`, with +y up on screen (looking straight up or down, -z is up
//! on screen).

use std::path::{Path, PathBuf};

use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::Size;
use embedded_graphics_simulator::SimulatorDisplay;
use glisten::SetupError;
use glisten::math::{I16F16, Rotation, Vec3};
use glisten::setup::Viewer as CoreViewer;
use glisten::setup::{
    Budget, DirectionalLight, Light, Lighting, Material, PointLight, SpotLight, demo,
};
use glisten::transform::MAX_DEPTH_RATIO;
use glisten::{
    Camera, Mesh, Object, OutputColor, Pose, RenderOptions, Shading, ShadingMode, Stats, TierTint,
    Viewport,
};
use toml::{Table, Value};

use crate::Error;
use crate::meshes::{self, Loaded};
use crate::run::Buffers;

/// The built-in scenes, `--scene NAME`: each a scene file of `sim/scenes/`.
pub const BUILT_IN_SCENES: [(&str, &str); 2] = [
    ("floor", include_str!("../scenes/floor.toml")),
    ("gems", include_str!("../scenes/gems.toml")),
];

/// The largest scene file read, in bytes.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;

/// The most objects of a scene, counting each material of an OBJ file as
/// one: the core's `MAX_OBJECTS`.
pub const MAX_OBJECTS: usize = glisten::MAX_OBJECTS;

/// The most lights of a scene (the core's `MAX_LIGHTS`).
pub const MAX_LIGHTS: usize = glisten::shade::MAX_LIGHTS;

/// The default camera position: the demo distance (3.3) in front of the
/// origin.
pub const DEFAULT_CAMERA_POSITION: [f64; 3] = [0.0, 0.0, 3.3];
/// The default near plane.
pub const DEFAULT_NEAR: f64 = 0.1;
/// The default far plane.
pub const DEFAULT_FAR: f64 = 20.0;

/// A scene as its file describes it (checked, not yet mapped to the core).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSpec {
    /// What the scene is called in messages: the file as given, or the
    /// built-in scene's name.
    pub name: String,
    /// Where relative mesh paths start: the scene file's directory.
    pub base: PathBuf,
    /// Background colour, 0..=255 per channel.
    pub background: [u8; 3],
    /// Ambient intensity per channel.
    pub ambient: [f32; 3],
    /// The camera.
    pub camera: CameraSpec,
    /// The lights, in the file's order; empty for the demo light.
    pub lights: Vec<LightSpec>,
    /// The objects, in the file's order (the order they are drawn in).
    pub objects: Vec<ObjectSpec>,
}

/// `[camera]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    /// Where the camera is, world space.
    pub position: [f64; 3],
    /// The point it looks at.
    pub target: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_y: f64,
    /// Near clipping distance.
    pub near: f64,
    /// Far clipping distance.
    pub far: f64,
    /// Where the viewer is for the specular term.
    pub viewer: Viewer,
}

/// `camera.viewer`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Viewer {
    /// At infinity along the view axis: one H per light and object.
    Infinite,
    /// At the camera: V and H per pixel.
    Local,
}

/// One `[[lights]]` entry, world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightSpec {
    /// `type = "directional"`.
    Directional {
        /// Towards the light.
        direction: [f64; 3],
        /// RGB intensity.
        intensity: [f32; 3],
    },
    /// `type = "point"`.
    Point {
        /// Where the light is.
        position: [f64; 3],
        /// RGB intensity.
        intensity: [f32; 3],
        /// `[a, b, c]` of `1 / (a + b d + c d^2)`.
        attenuation: [f64; 3],
    },
    /// `type = "spot"`.
    Spot {
        /// Where the light is.
        position: [f64; 3],
        /// Where it points.
        direction: [f64; 3],
        /// Full intensity within this angle of `direction`, degrees.
        inner: f64,
        /// Zero beyond this angle, degrees.
        outer: f64,
        /// RGB intensity.
        intensity: [f32; 3],
        /// `[a, b, c]` of `1 / (a + b d + c d^2)`.
        attenuation: [f64; 3],
    },
}

impl LightSpec {
    /// The `type` name.
    pub fn type_name(&self) -> &'static str {
        match self {
            Self::Directional { .. } => "directional",
            Self::Point { .. } => "point",
            Self::Spot { .. } => "spot",
        }
    }
}

/// One `[[objects]]` entry.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectSpec {
    /// `mesh` as written.
    pub mesh: String,
    /// Whether `mesh` names a built-in mesh (else an OBJ file).
    pub built_in: bool,
    /// The OBJ file (relative to the scene file's directory), for a file.
    pub path: Option<PathBuf>,
    /// Centre and scale to the unit sphere first.
    pub fit: bool,
    /// World position of the (fitted) model's centre.
    pub position: [f64; 3],
    /// Degrees about x, then y, then z.
    pub rotation: [f64; 3],
    /// Uniform scale.
    pub scale: f64,
    /// The material for the whole mesh; `None`: the OBJ's own, else the
    /// demo plastic.
    pub material: Option<Material>,
}

/// Reads the scene `arg` names: a built-in scene ([`BUILT_IN_SCENES`]), or
/// a scene file.
pub fn load(arg: &str) -> Result<SceneSpec, Error> {
    if let Some((name, text)) = BUILT_IN_SCENES.iter().find(|(name, _)| *name == arg) {
        return parse(text, name, Path::new(".")).map_err(Error::input);
    }
    let path = Path::new(arg);
    let text = read_scene_file(path)?;
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parse(&text, arg, base).map_err(Error::input)
}

/// The file `--scene` reads, if it names one.
pub fn input_path(arg: &str) -> Option<PathBuf> {
    (!BUILT_IN_SCENES.iter().any(|(name, _)| *name == arg)).then(|| PathBuf::from(arg))
}

fn read_scene_file(path: &Path) -> Result<String, Error> {
    let shown = path.display();
    let names: Vec<&str> = BUILT_IN_SCENES.iter().map(|(n, _)| *n).collect();
    let meta = std::fs::metadata(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound && path.extension().is_none() {
            Error::input(format!(
                "unknown scene '{shown}': expected {} or the path of a scene file",
                names.join(", ")
            ))
        } else {
            Error::input(format!("cannot read scene file {shown}: {e}"))
        }
    })?;
    if meta.is_dir() {
        return Err(Error::input(format!(
            "cannot read scene file {shown}: it is a directory"
        )));
    }
    if meta.len() > MAX_SCENE_BYTES {
        return Err(Error::input(format!(
            "scene file {shown} is larger than {MAX_SCENE_BYTES} bytes"
        )));
    }
    let bytes = std::fs::read(path)
        .map_err(|e| Error::input(format!("cannot read scene file {shown}: {e}")))?;
    String::from_utf8(bytes)
        .map_err(|_| Error::input(format!("scene file {shown} is not UTF-8 text")))
}

/// Parses and checks the text of scene file `name` (mesh paths relative to
/// `base`). The error is one line: the name, the key and what is wrong.
pub fn parse(text: &str, name: &str, base: &Path) -> Result<SceneSpec, String> {
    let table: Table = text.parse().map_err(|e: toml::de::Error| {
        let at = e.span().map_or(String::new(), |span| {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!(" at line {line}, column {column}")
        });
        let message: Vec<&str> = e.message().lines().map(str::trim).collect();
        format!("{name}: not valid TOML{at}: {}", message.join(" "))
    })?;
    parse_table(&table, name, base).map_err(|e| format!("{name}: {e}"))
}

/// A key's value and its full name for messages.
struct Key<'a> {
    name: String,
    value: &'a Value,
}

/// The entries of `table` (named `path`, "" at the top): each key must be
/// one of `allowed`.
fn check_keys(table: &Table, path: &str, allowed: &[&str]) -> Result<(), String> {
    for key in table.keys() {
        if !allowed.contains(&key.as_str()) {
            return Err(format!(
                "{}: unknown key (expected {})",
                join(path, key),
                allowed.join(", ")
            ));
        }
    }
    Ok(())
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn get<'a>(table: &'a Table, path: &str, key: &str) -> Option<Key<'a>> {
    table.get(key).map(|value| Key {
        name: join(path, key),
        value,
    })
}

fn required<'a>(table: &'a Table, path: &str, key: &str) -> Result<Key<'a>, String> {
    get(table, path, key).ok_or_else(|| format!("{}: missing", join(path, key)))
}

impl Key<'_> {
    fn fail<T>(&self, what: impl std::fmt::Display) -> Result<T, String> {
        Err(format!("{}: {what}", self.name))
    }

    fn number(&self) -> Result<f64, String> {
        let v = match self.value {
            Value::Float(v) => *v,
            Value::Integer(v) => *v as f64,
            other => return self.fail(format!("expected a number, not {}", other.type_str())),
        };
        if v.is_finite() {
            Ok(v)
        } else {
            self.fail("expected a finite number")
        }
    }

    fn number_in(&self, min: f64, max: f64) -> Result<f64, String> {
        let v = self.number()?;
        if (min..=max).contains(&v) {
            Ok(v)
        } else {
            self.fail(format!(
                "{v} is out of range: it must be within {min}..={max}"
            ))
        }
    }

    fn triple(&self) -> Result<[f64; 3], String> {
        let bad = || self.fail("expected an array of three numbers, e.g. [0.0, 1.0, 0.0]");
        let Value::Array(items) = self.value else {
            return bad();
        };
        if items.len() != 3 {
            return bad();
        }
        let mut out = [0.0; 3];
        for (k, (o, item)) in out.iter_mut().zip(items).enumerate() {
            *o = Key {
                name: format!("{}[{k}]", self.name),
                value: item,
            }
            .number()?;
        }
        Ok(out)
    }

    fn triple_in(&self, min: f64, max: f64) -> Result<[f64; 3], String> {
        let v = self.triple()?;
        if v.iter().all(|c| (min..=max).contains(c)) {
            Ok(v)
        } else {
            self.fail(format!("each component must be within {min}..={max}"))
        }
    }

    fn direction(&self) -> Result<[f64; 3], String> {
        let v = self.triple()?;
        if v.iter().all(|&c| c == 0.0) {
            self.fail("a direction must not be zero")
        } else {
            Ok(v)
        }
    }

    fn string(&self) -> Result<&str, String> {
        match self.value {
            Value::String(s) => Ok(s),
            other => self.fail(format!("expected a string, not {}", other.type_str())),
        }
    }

    fn boolean(&self) -> Result<bool, String> {
        match self.value {
            Value::Boolean(b) => Ok(*b),
            other => self.fail(format!("expected true or false, not {}", other.type_str())),
        }
    }

    fn table(&self) -> Result<&Table, String> {
        match self.value {
            Value::Table(t) => Ok(t),
            other => self.fail(format!("expected a table, not {}", other.type_str())),
        }
    }

    /// An array of tables (`[[NAME]]`).
    fn tables(&self) -> Result<Vec<&Table>, String> {
        let bad = || {
            format!(
                "{}: expected an array of tables ([[...]] entries)",
                self.name
            )
        };
        let Value::Array(items) = self.value else {
            return Err(bad());
        };
        items
            .iter()
            .map(|item| match item {
                Value::Table(t) => Ok(t),
                _ => Err(bad()),
            })
            .collect()
    }
}

/// Largest magnitude of a world coordinate.
pub const MAX_COORDINATE: f64 = 30000.0;

/// An intensity channel's range (the core's).
const MAX_INTENSITY: f64 = 16.0;

/// How far a point or spot light may be from the camera on each axis of
/// its view (the core's limit).
pub const MAX_LIGHT_DISTANCE: f64 = 4096.0;

fn to_f32(v: [f64; 3]) -> [f32; 3] {
    v.map(|c| c as f32)
}

fn parse_table(table: &Table, name: &str, base: &Path) -> Result<SceneSpec, String> {
    check_keys(
        table,
        "",
        &["background", "ambient", "camera", "lights", "objects"],
    )?;
    let background = match get(table, "", "background") {
        None => [0; 3],
        Some(key) => {
            let bad = || key.fail("expected three whole numbers in 0..=255, e.g. [0, 0, 0]");
            let Value::Array(items) = key.value else {
                return bad();
            };
            if items.len() != 3 {
                return bad();
            }
            let mut out = [0u8; 3];
            for (o, item) in out.iter_mut().zip(items) {
                match item {
                    Value::Integer(v) if (0..=255).contains(v) => *o = *v as u8,
                    _ => return bad(),
                }
            }
            out
        }
    };
    let ambient = match get(table, "", "ambient") {
        None => demo::AMBIENT,
        Some(key) => to_f32(key.triple_in(0.0, MAX_INTENSITY)?),
    };
    let camera = match get(table, "", "camera") {
        None => parse_camera(&Table::new())?,
        Some(key) => parse_camera(key.table()?)?,
    };
    let lights = match get(table, "", "lights") {
        None => Vec::new(),
        Some(key) => {
            let entries = key.tables()?;
            if entries.len() > MAX_LIGHTS {
                return key.fail(format!(
                    "{} lights; at most {MAX_LIGHTS} are supported",
                    entries.len()
                ));
            }
            entries
                .iter()
                .enumerate()
                .map(|(k, t)| parse_light(t, &format!("lights[{k}]")))
                .collect::<Result<_, _>>()?
        }
    };
    let key = required(table, "", "objects")?;
    let entries = key.tables()?;
    if entries.is_empty() {
        return key.fail("at least one object is needed");
    }
    if entries.len() > MAX_OBJECTS {
        return key.fail(format!(
            "{} objects; at most {MAX_OBJECTS} are rendered in one frame",
            entries.len()
        ));
    }
    let objects = entries
        .iter()
        .enumerate()
        .map(|(k, t)| parse_object(t, &format!("objects[{k}]"), base))
        .collect::<Result<_, _>>()?;
    Ok(SceneSpec {
        name: name.to_string(),
        base: base.to_path_buf(),
        background,
        ambient,
        camera,
        lights,
        objects,
    })
}

fn parse_camera(t: &Table) -> Result<CameraSpec, String> {
    let path = "camera";
    check_keys(
        t,
        path,
        &["position", "target", "fov_y", "near", "far", "viewer"],
    )?;
    let point = |key: &str, default: [f64; 3]| match get(t, path, key) {
        None => Ok(default),
        Some(k) => k.triple_in(-MAX_COORDINATE, MAX_COORDINATE),
    };
    let position = point("position", DEFAULT_CAMERA_POSITION)?;
    let target = point("target", [0.0; 3])?;
    if position == target {
        return Err("camera.target: must differ from camera.position".into());
    }
    let fov_y = match get(t, path, "fov_y") {
        None => f64::from(demo::FOV_Y_DEGREES),
        Some(k) => k.number_in(1.0, 170.0)?,
    };
    let near = match get(t, path, "near") {
        None => DEFAULT_NEAR,
        Some(k) => k.number_in(1.0 / 256.0, 32767.0)?,
    };
    let far = match get(t, path, "far") {
        None => DEFAULT_FAR,
        Some(k) => {
            let far = k.number_in(1.0 / 256.0, 32767.0)?;
            if far <= near {
                return k.fail(format!("must be beyond camera.near ({near})"));
            }
            far
        }
    };
    if far > near * MAX_DEPTH_RATIO as f64 {
        return Err(format!(
            "camera.far: far / near is {}; at most {MAX_DEPTH_RATIO} is supported (move near out or far in)",
            far / near
        ));
    }
    if far <= near {
        return Err(format!("camera.near: must be below camera.far ({far})"));
    }
    let viewer = match get(t, path, "viewer") {
        None => Viewer::Infinite,
        Some(k) => match k.string()? {
            "infinite" => Viewer::Infinite,
            "local" => Viewer::Local,
            other => return k.fail(format!("'{other}': expected \"infinite\" or \"local\"")),
        },
    };
    Ok(CameraSpec {
        position,
        target,
        fov_y,
        near,
        far,
        viewer,
    })
}

fn parse_light(t: &Table, path: &str) -> Result<LightSpec, String> {
    let kind = required(t, path, "type")?;
    let kind_name = kind.string()?;
    let intensity = || match get(t, path, "intensity") {
        None => Ok([1.0; 3]),
        Some(k) => k.triple_in(0.0, MAX_INTENSITY).map(to_f32),
    };
    // The core's limits: a > 0, b / a and c / a below 32768, and the
    // brightest the light gets (at d = 0), intensity / a, within 16.
    let attenuation = |intensity: [f32; 3]| match get(t, path, "attenuation") {
        None => Ok([1.0, 0.0, 0.0]),
        Some(k) => {
            let v = k.triple()?;
            let [a, b, c] = v;
            let brightest = intensity.iter().fold(0.0f64, |m, &i| m.max(f64::from(i))) / a;
            if v.iter().any(|&c| c < 0.0) {
                k.fail("a, b and c of 1 / (a + b d + c d^2) must not be negative")
            } else if v.iter().all(|&c| c == 0.0) {
                k.fail("a, b and c of 1 / (a + b d + c d^2) must not all be zero")
            } else if a == 0.0 {
                k.fail("a of 1 / (a + b d + c d^2) must be above 0 (the light is intensity / a at d = 0)")
            } else if b / a >= 32768.0 || c / a >= 32768.0 {
                k.fail("b / a and c / a of 1 / (a + b d + c d^2) must be below 32768")
            } else if brightest > MAX_INTENSITY {
                k.fail(format!(
                    "the light at d = 0, intensity / a, is {brightest}; at most {MAX_INTENSITY} is supported (raise a or lower {path}.intensity)"
                ))
            } else {
                Ok(v)
            }
        }
    };
    let position = || required(t, path, "position")?.triple_in(-MAX_COORDINATE, MAX_COORDINATE);
    match kind_name {
        "directional" => {
            check_keys(t, path, &["type", "direction", "intensity"])?;
            Ok(LightSpec::Directional {
                direction: required(t, path, "direction")?.direction()?,
                intensity: intensity()?,
            })
        }
        "point" => {
            check_keys(t, path, &["type", "position", "intensity", "attenuation"])?;
            let intensity = intensity()?;
            Ok(LightSpec::Point {
                position: position()?,
                intensity,
                attenuation: attenuation(intensity)?,
            })
        }
        "spot" => {
            check_keys(
                t,
                path,
                &[
                    "type",
                    "position",
                    "direction",
                    "inner",
                    "outer",
                    "intensity",
                    "attenuation",
                ],
            )?;
            let position = position()?;
            let direction = required(t, path, "direction")?.direction()?;
            let outer_key = required(t, path, "outer")?;
            let outer = outer_key.number_in(0.0, 90.0)?;
            if outer == 0.0 {
                return outer_key.fail("the outer cone angle must be above 0 degrees");
            }
            let inner_key = required(t, path, "inner")?;
            let inner = inner_key.number_in(0.0, 90.0)?;
            if inner > outer {
                return inner_key.fail(format!(
                    "{inner} is beyond {path}.outer ({outer}): the inner cone must be within the outer one"
                ));
            }
            let intensity = intensity()?;
            Ok(LightSpec::Spot {
                position,
                direction,
                inner,
                outer,
                intensity,
                attenuation: attenuation(intensity)?,
            })
        }
        other => kind.fail(format!(
            "'{other}': expected \"directional\", \"point\" or \"spot\""
        )),
    }
}

fn parse_object(t: &Table, path: &str, base: &Path) -> Result<ObjectSpec, String> {
    check_keys(
        t,
        path,
        &["mesh", "fit", "position", "rotation", "scale", "material"],
    )?;
    let mesh = required(t, path, "mesh")?.string()?.to_string();
    let built_in = glisten_mesh::shapes::is_built_in(&mesh);
    let fit = match get(t, path, "fit") {
        None => true,
        Some(k) => k.boolean()?,
    };
    let position = match get(t, path, "position") {
        None => [0.0; 3],
        Some(k) => k.triple_in(-MAX_COORDINATE, MAX_COORDINATE)?,
    };
    let rotation = match get(t, path, "rotation") {
        None => [0.0; 3],
        Some(k) => k.triple()?,
    };
    let scale = match get(t, path, "scale") {
        None => 1.0,
        Some(k) => {
            let s = k.number()?;
            if !(s > 0.0 && s < 128.0) {
                return k.fail(format!(
                    "{s} is out of range: it must be above 0 and below 128"
                ));
            }
            s
        }
    };
    let material = match get(t, path, "material") {
        None => None,
        Some(k) => Some(parse_material(k.table()?, &k.name)?),
    };
    Ok(ObjectSpec {
        path: (!built_in).then(|| base.join(&mesh)),
        mesh,
        built_in,
        fit,
        position,
        rotation,
        scale,
        material,
    })
}

fn parse_material(t: &Table, path: &str) -> Result<Material, String> {
    check_keys(t, path, &["color", "ka", "kd", "ks", "shininess"])?;
    let mut m = Material::PLASTIC;
    if let Some(k) = get(t, path, "color") {
        m.color = to_f32(k.triple_in(0.0, 1.0)?);
    }
    for (key, field) in [("ka", &mut m.ka), ("kd", &mut m.kd), ("ks", &mut m.ks)] {
        if let Some(k) = get(t, path, key) {
            *field = k.number_in(0.0, 16.0)? as f32;
        }
    }
    if let Some(k) = get(t, path, "shininess") {
        let max = glisten::math::pow::MAX_SHININESS;
        match k.value {
            Value::Integer(n) if (1..=i64::from(max)).contains(n) => m.shininess = *n as u16,
            _ => return k.fail(format!("expected a whole number within 1..={max}")),
        }
    }
    Ok(m)
}

/// A 3x3 matrix, rows.
type Mat3 = [[f64; 3]; 3];

fn apply(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| m[i][k] * v[k]).sum())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[i] - b[i])
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let len = v.iter().map(|c| c * c).sum::<f64>().sqrt();
    v.map(|c| c / len)
}

/// Rotation by `degrees` about x, then y, then z (`Rz Ry Rx`), in Q30 with
/// the core's rotations of binary angles, as `--yaw` and `--pitch` turn a
/// model: so a scene seen by the demo camera poses a mesh exactly as the
/// turntable does.
fn rotation_xyz(degrees: [f64; 3]) -> Rotation {
    let [x, y, z] = degrees.map(crate::stage::angle);
    Rotation::about_z(z)
        .then_after(Rotation::about_y(y))
        .then_after(Rotation::about_x(x))
}

/// The world-to-view rotation of a camera at `eye` looking at `target`
/// (rows: right, up, backwards), +y up on screen; looking straight up or
/// down, -z is up on screen.
pub fn look_at(eye: [f64; 3], target: [f64; 3]) -> [[f64; 3]; 3] {
    let forward = normalize(sub(target, eye));
    let mut right = cross(forward, [0.0, 1.0, 0.0]);
    if right.iter().map(|c| c * c).sum::<f64>() < 1e-12 {
        right = cross(forward, [0.0, 0.0, -1.0]);
    }
    let right = normalize(right);
    let up = cross(right, forward);
    [right, up, forward.map(|c| -c)]
}

/// The Q30 rotation of a rotation matrix.
fn q30(m: &Mat3) -> Rotation {
    Rotation(m.map(|row| row.map(|c| (c * f64::from(1u32 << 30)).round() as i32)))
}

fn fixed(v: f64) -> I16F16 {
    I16F16::from_bits((v * 65536.0).round() as i32)
}

impl SceneSpec {
    /// The camera position of frame `frame` of `frames`: turned about the
    /// vertical axis through the target by `frame / frames` of a turn.
    pub fn eye(&self, frame: u32, frames: u32) -> [f64; 3] {
        let angle = std::f64::consts::TAU * f64::from(frame) / f64::from(frames.max(1));
        let [x, y, z] = sub(self.camera.position, self.camera.target);
        let (s, c) = angle.sin_cos();
        let t = self.camera.target;
        [t[0] + c * x + s * z, t[1] + y, t[2] - s * x + c * z]
    }

    /// The core's camera for `viewport`.
    pub fn core_camera(&self, viewport: Viewport) -> Result<Camera, Error> {
        let c = &self.camera;
        Camera::perspective(viewport, c.fov_y as f32, c.near as f32, c.far as f32)
            .map_err(|e| Error::input(format!("{}: camera: {e}", self.name)))
    }

    /// Where the viewer is, mapped to the core: `"local"` puts it at the
    /// camera (the view-space origin), so V and H vary per pixel.
    pub fn viewer(&self) -> CoreViewer {
        match self.camera.viewer {
            Viewer::Infinite => CoreViewer::Infinite,
            Viewer::Local => CoreViewer::Local,
        }
    }

    /// The lights and the viewer mapped to the core, in view space for the
    /// camera at `eye` with the world-to-view rotation `view` ([`look_at`]):
    /// a directional light's direction is `view direction`, a point or spot
    /// light's position `view (position - eye)` and a spot's direction
    /// `view direction`; the attenuation is the file's, in world units (the
    /// view is a rotation: distances are the same). Without `[[lights]]`,
    /// the demo light (fixed to the camera).
    ///
    /// A light farther than the core takes (4096 units on an axis) from the
    /// camera of this frame is refused, naming its `position`.
    pub fn lighting(&self, eye: [f64; 3], view: &[[f64; 3]; 3]) -> Result<Lighting, Error> {
        let mut lighting = Lighting::new(self.ambient).with_viewer(self.viewer());
        if self.lights.is_empty() {
            lighting = lighting
                .with_light(demo::LIGHT)
                .map_err(|e| Error::Internal(format!("the demo light: {e}")))?;
        }
        let position_of = |k: usize, position: [f64; 3]| {
            let p = apply(view, sub(position, eye));
            if p.iter().any(|c| c.abs() > MAX_LIGHT_DISTANCE) {
                return Err(Error::input(format!(
                    "{}: lights[{k}].position: more than {MAX_LIGHT_DISTANCE} units from the camera (at [{}, {}, {}]) on an axis of its view",
                    self.name, eye[0], eye[1], eye[2]
                )));
            }
            Ok(to_f32(p))
        };
        for (k, light) in self.lights.iter().enumerate() {
            let core: Light = match *light {
                LightSpec::Directional {
                    direction,
                    intensity,
                } => DirectionalLight::new(to_f32(apply(view, direction)), intensity).into(),
                LightSpec::Point {
                    position,
                    intensity,
                    attenuation,
                } => PointLight::new(position_of(k, position)?, intensity, to_f32(attenuation))
                    .into(),
                LightSpec::Spot {
                    position,
                    direction,
                    inner,
                    outer,
                    intensity,
                    attenuation,
                } => SpotLight::new(
                    PointLight::new(position_of(k, position)?, intensity, to_f32(attenuation)),
                    to_f32(apply(view, direction)),
                    inner as f32,
                    outer as f32,
                )
                .into(),
            };
            lighting = lighting
                .with_light(core)
                .map_err(|e| Error::input(format!("{}: lights[{k}]: {e}", self.name)))?;
        }
        Ok(lighting)
    }

    /// The `[[lights]]` index of the core's light `index`: the core numbers
    /// the directional lights first, then the point and spot lights, each
    /// in the order they were added.
    pub fn light_key(&self, index: usize) -> usize {
        let directional = self
            .lights
            .iter()
            .enumerate()
            .filter(|(_, l)| matches!(l, LightSpec::Directional { .. }));
        let local = self
            .lights
            .iter()
            .enumerate()
            .filter(|(_, l)| !matches!(l, LightSpec::Directional { .. }));
        directional
            .chain(local)
            .nth(index)
            .map_or(index, |(k, _)| k)
    }

    /// A one-line error for the core's refusal `e` of object `object`'s
    /// shading: a light's names its `[[lights]]` entry (and the object,
    /// whose material the limit depends on), anything else the material.
    fn shading_error(&self, object: usize, e: SetupError) -> Error {
        match e {
            SetupError::Light { index, reason } if !self.lights.is_empty() => {
                Error::input(format!(
                    "{}: lights[{}]: {reason} (with objects[{object}].material)",
                    self.name,
                    self.light_key(index)
                ))
            }
            e => Error::input(format!("{}: objects[{object}].material: {e}", self.name)),
        }
    }

    /// The files the scene reads: its OBJ meshes.
    pub fn mesh_files(&self) -> Vec<&Path> {
        self.objects
            .iter()
            .filter_map(|o| o.path.as_deref())
            .collect()
    }

    /// Loads every object's mesh, with the loader's warnings (each naming
    /// its object). A missing or bad mesh names its object's `mesh` key.
    pub fn load_meshes(&self) -> Result<(Vec<Loaded>, Vec<String>), Error> {
        let mut loaded = Vec::with_capacity(self.objects.len());
        let mut warnings = Vec::new();
        for (k, object) in self.objects.iter().enumerate() {
            let what = format!("{}: objects[{k}].mesh", self.name);
            let l = match &object.path {
                None => meshes::built_in(&object.mesh).map(|mesh| Loaded {
                    mesh,
                    materials: Vec::new(),
                    warnings: Vec::new(),
                }),
                Some(path) => {
                    if !path.exists() && path.symlink_metadata().is_err() {
                        return Err(Error::input(format!(
                            "{what}: '{}' is neither a built-in mesh ({}) nor a file ({} does not exist)",
                            object.mesh,
                            meshes::BUILT_IN.join(", "),
                            path.display()
                        )));
                    }
                    meshes::load_obj_with_warnings(path)
                }
            }
            .map_err(|e| Error::input(format!("{what}: {e}")))?;
            warnings.extend(
                l.warnings
                    .iter()
                    .map(|w| format!("{}: objects[{k}]: {w}", self.name)),
            );
            loaded.push(l);
        }
        let count: usize = self
            .objects
            .iter()
            .zip(&loaded)
            .map(|(o, l)| parts_of(o, l).len())
            .sum();
        if count > MAX_OBJECTS {
            return Err(Error::input(format!(
                "{}: objects: {count} objects, counting each material of an OBJ file as one; at most {MAX_OBJECTS} are rendered in one frame",
                self.name
            )));
        }
        Ok((loaded, warnings))
    }
}

/// The parts an object renders as: one per material range of its file
/// (material `None`: the demo plastic), or the whole mesh in the object's
/// material.
fn parts_of(object: &ObjectSpec, loaded: &Loaded) -> Vec<(std::ops::Range<usize>, Material)> {
    let all = 0..loaded.mesh.triangles.len();
    match (object.material, loaded.materials.as_slice()) {
        (Some(m), _) => vec![(all, m)],
        (None, []) => vec![(all, Material::PLASTIC)],
        (None, ranges) => ranges
            .iter()
            .map(|r| (r.triangles.clone(), r.material.unwrap_or(Material::PLASTIC)))
            .collect(),
    }
}

/// The shading of each of `materials` (with the first object that has it,
/// for messages) under `lighting`.
fn shadings<C: OutputColor>(
    spec: &SceneSpec,
    materials: &[(usize, Material)],
    lighting: &Lighting,
) -> Result<Vec<(Material, Shading<C>)>, Error> {
    materials
        .iter()
        .map(|(object, material)| {
            Shading::<C>::new(material, lighting, Budget::default())
                .map(|s| (*material, s))
                .map_err(|e| spec.shading_error(*object, e))
        })
        .collect()
}

/// The checks a scene file's light `light` (named `path`) passes, on its
/// values: finite coordinates within [`MAX_COORDINATE`], a direction that
/// is not zero, intensities and attenuation as [`parse`] takes them, cones
/// within 0..=90 degrees. For a light made in code, such as the live
/// window's moved light.
pub fn check_light(light: &LightSpec, path: &str) -> Result<(), String> {
    let finite = |v: &[f64]| v.iter().all(|c| c.is_finite());
    let position = |p: [f64; 3]| {
        if finite(&p) && p.iter().all(|c| c.abs() <= MAX_COORDINATE) {
            Ok(())
        } else {
            Err(format!(
                "{path}.position: each component must be within {}..={MAX_COORDINATE}",
                -MAX_COORDINATE
            ))
        }
    };
    let direction = |d: [f64; 3]| {
        if finite(&d) && d.iter().any(|&c| c != 0.0) {
            Ok(())
        } else {
            Err(format!(
                "{path}.direction: a direction must be finite and not zero"
            ))
        }
    };
    let intensity = |i: [f32; 3]| {
        if i.iter().all(|&c| (0.0..=MAX_INTENSITY as f32).contains(&c)) {
            Ok(())
        } else {
            Err(format!(
                "{path}.intensity: each component must be within 0..={MAX_INTENSITY}"
            ))
        }
    };
    let attenuation = |[a, b, c]: [f64; 3], i: [f32; 3]| {
        let brightest = i.iter().fold(0.0f64, |m, &i| m.max(f64::from(i))) / a;
        if finite(&[a, b, c])
            && a > 0.0
            && b >= 0.0
            && c >= 0.0
            && b / a < 32768.0
            && c / a < 32768.0
            && brightest <= MAX_INTENSITY
        {
            Ok(())
        } else {
            Err(format!("{path}.attenuation: out of range"))
        }
    };
    match *light {
        LightSpec::Directional {
            direction: d,
            intensity: i,
        } => {
            direction(d)?;
            intensity(i)
        }
        LightSpec::Point {
            position: p,
            intensity: i,
            attenuation: a,
        } => {
            position(p)?;
            intensity(i)?;
            attenuation(a, i)
        }
        LightSpec::Spot {
            position: p,
            direction: d,
            inner,
            outer,
            intensity: i,
            attenuation: a,
        } => {
            position(p)?;
            direction(d)?;
            if !(0.0 < outer && outer <= 90.0 && 0.0 <= inner && inner <= outer) {
                return Err(format!(
                    "{path}.inner, {path}.outer: expected 0 <= inner <= outer <= 90, outer above 0"
                ));
            }
            intensity(i)?;
            attenuation(a, i)
        }
    }
}

/// One part of an object: a mesh over the triangles of one material.
#[derive(Debug)]
struct Part<'m> {
    object: usize,
    mesh: Mesh<'m>,
    material: Material,
}

/// A renderer for a scene in colour format `C`, with its buffers, reused
/// frame after frame.
#[derive(Debug)]
pub struct SceneRenderer<'m, C: OutputColor> {
    /// The scene, its own copy: the live window moves its lights
    /// ([`SceneRenderer::set_light`]).
    spec: SceneSpec,
    parts: Vec<Part<'m>>,
    camera: Camera,
    background: C,
    buffers: Buffers<C>,
}

impl<'m, C: OutputColor + From<Rgb888>> SceneRenderer<'m, C> {
    /// A renderer of `spec` with its meshes `loaded` ([`SceneSpec::load_meshes`])
    /// for `viewport`, in bands of `band` rows (`None`: the whole frame).
    pub fn new(
        spec: &SceneSpec,
        loaded: &'m [Loaded],
        viewport: Viewport,
        band: Option<u16>,
    ) -> Result<Self, Error> {
        // The lights are checked before anything is drawn (and again each
        // frame, as the camera moves).
        let eye = spec.camera.position;
        spec.lighting(eye, &look_at(eye, spec.camera.target))?;
        let camera = spec.core_camera(viewport)?;
        let mut parts = Vec::new();
        for (k, (object, l)) in spec.objects.iter().zip(loaded).enumerate() {
            for (triangles, material) in parts_of(object, l) {
                let mesh = l
                    .mesh
                    .sub_mesh(triangles)
                    .map_err(|e| Error::input(format!("{}: objects[{k}].mesh: {e}", spec.name)))?;
                parts.push(Part {
                    object: k,
                    mesh,
                    material,
                });
            }
        }
        let vertices = parts.iter().map(|p| p.mesh.vertex_count()).sum();
        let triangles: usize = parts.iter().map(|p| p.mesh.triangle_count()).sum();
        let [r, g, b] = spec.background;
        let background = C::from(Rgb888::new(r, g, b));
        Ok(Self {
            spec: spec.clone(),
            parts,
            camera,
            background,
            buffers: Buffers::new(vertices, triangles, viewport, band, background),
        })
    }

    /// The background colour.
    pub fn background(&self) -> C {
        self.background
    }

    /// The number of objects the core draws (an OBJ file's materials one
    /// each).
    pub fn object_count(&self) -> usize {
        self.parts.len()
    }

    /// Vertices and triangles over all the scene's objects (an OBJ file's
    /// vertices counted once, though each of its materials' objects
    /// transforms them all).
    pub fn size(&self) -> (usize, usize) {
        let mut vertices = 0;
        for (k, part) in self.parts.iter().enumerate() {
            if k == 0 || self.parts[k - 1].object != part.object {
                vertices += part.mesh.vertex_count();
            }
        }
        let triangles = self.parts.iter().map(|p| p.mesh.triangle_count()).sum();
        (vertices, triangles)
    }

    /// The number of distinct materials.
    pub fn material_count(&self) -> usize {
        let mut seen: Vec<Material> = Vec::new();
        for p in &self.parts {
            if !seen.contains(&p.material) {
                seen.push(p.material);
            }
        }
        seen.len()
    }

    /// The number of lights drawn.
    pub fn light_count(&self) -> usize {
        self.spec.lights.len().max(1)
    }

    /// The scene it renders (with the lights as [`SceneRenderer::set_light`]
    /// left them).
    pub fn spec(&self) -> &SceneSpec {
        &self.spec
    }

    /// Replaces `[[lights]]` entry `index` with `light` (the live window
    /// moves the first light), after checking it as a scene file's light is
    /// checked, coordinates, direction and attenuation, and then for every
    /// camera of an orbit of `frames` frames as [`SceneRenderer::render`]
    /// checks it each frame: within 4096 units of the camera, and within
    /// what every object's material takes. A light refused leaves the scene
    /// as it was; the error is one line naming the light.
    pub fn set_light(&mut self, index: usize, light: LightSpec, frames: u32) -> Result<(), Error> {
        if index >= self.spec.lights.len() {
            return Err(Error::input(format!(
                "{}: lights[{index}]: the scene has {} light{}",
                self.spec.name,
                self.spec.lights.len(),
                if self.spec.lights.len() == 1 { "" } else { "s" }
            )));
        }
        check_light(&light, &format!("lights[{index}]"))
            .map_err(|e| Error::input(format!("{}: {e}", self.spec.name)))?;
        let mut spec = self.spec.clone();
        spec.lights[index] = light;
        let materials = self.materials();
        for frame in 0..frames.max(1) {
            let eye = spec.eye(frame, frames);
            let lighting = spec.lighting(eye, &look_at(eye, spec.camera.target))?;
            // The cut-offs do not depend on where the light is; the core's
            // limits (its brightness against the material) are checked once.
            if frame == 0 {
                shadings::<C>(&spec, &materials, &lighting)?;
            }
        }
        self.spec = spec;
        Ok(())
    }

    /// Each distinct material once, with the first object that has it.
    fn materials(&self) -> Vec<(usize, Material)> {
        let mut out: Vec<(usize, Material)> = Vec::new();
        for part in &self.parts {
            if !out.iter().any(|(_, m)| *m == part.material) {
                out.push((part.object, part.material));
            }
        }
        out
    }

    /// Renders frame `frame` of `frames` (the camera orbits the target) in
    /// `mode` into `display`.
    pub fn render(
        &mut self,
        frame: u32,
        frames: u32,
        mode: ShadingMode,
        display: &mut SimulatorDisplay<C>,
    ) -> Result<Stats, Error> {
        self.render_tinted(frame, frames, mode, None, display)
    }

    /// [`SceneRenderer::render`], with `tint` the tier overlay (each
    /// triangle's pixels blended 50/50 with its tier's colour, as the live
    /// window's `o` shows it).
    pub fn render_tinted(
        &mut self,
        frame: u32,
        frames: u32,
        mode: ShadingMode,
        tint: Option<TierTint<C>>,
        display: &mut SimulatorDisplay<C>,
    ) -> Result<Stats, Error> {
        let materials = self.materials();
        let spec = &self.spec;
        let eye = spec.eye(frame, frames);
        let view = look_at(eye, spec.camera.target);
        let lighting = spec.lighting(eye, &view)?;
        let shadings = shadings::<C>(spec, &materials, &lighting)?;
        let mut objects = Vec::with_capacity(self.parts.len());
        for part in &self.parts {
            let object = &spec.objects[part.object];
            let (pivot, factor) = if object.fit {
                let (centre, radius) = part.mesh.bounding_sphere();
                (centre, 1.0 / radius.to_num::<f64>().max(1.0 / 65536.0))
            } else {
                (Vec3::ZERO, 1.0)
            };
            let position = apply(&view, sub(object.position, eye));
            if position.iter().any(|c| c.abs() >= 32767.0) {
                return Err(Error::input(format!(
                    "{}: objects[{}].position: more than 32767 units from the camera",
                    spec.name, part.object
                )));
            }
            let pose = Pose {
                rotation: q30(&view).then_after(rotation_xyz(object.rotation)),
                scale: fixed(object.scale * factor),
                pivot,
                position: Vec3::new(fixed(position[0]), fixed(position[1]), fixed(position[2])),
            };
            pose.validate().map_err(|e| {
                Error::input(format!("{}: objects[{}]: {e}", spec.name, part.object))
            })?;
            let shading = shadings
                .iter()
                .find(|(m, _)| *m == part.material)
                .map(|(_, s)| s)
                .ok_or_else(|| Error::Internal("a part without its shading".into()))?;
            objects.push(Object {
                mesh: part.mesh,
                shading,
                pose,
            });
        }
        let mut options = RenderOptions::new(self.background).with_mode(mode);
        options.tier_tint = tint;
        self.buffers
            .render_buffers()
            .render_objects(&self.camera, &objects, options, display)
            .map_err(|e| match e {
                glisten::RenderError::Pose(e) => Error::input(format!("{}: {e}", spec.name)),
                e => Error::Internal(e.to_string()),
            })
    }

    /// A display of `viewport`'s size, filled with the background.
    pub fn new_display(&self) -> SimulatorDisplay<C> {
        let v = self.camera.viewport();
        SimulatorDisplay::with_default_color(
            Size::new(u32::from(v.width()), u32::from(v.height())),
            self.background,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_ok(text: &str) -> SceneSpec {
        parse(text, "t.toml", Path::new(".")).unwrap()
    }

    fn parse_err(text: &str) -> String {
        let e = parse(text, "t.toml", Path::new(".")).unwrap_err();
        assert!(!e.contains('\n'), "one line: {e}");
        e
    }

    #[test]
    fn the_built_in_scenes_parse() {
        for (name, text) in BUILT_IN_SCENES {
            parse(text, name, Path::new(".")).unwrap();
        }
    }

    #[test]
    fn defaults() {
        let s = parse_ok("[[objects]]\nmesh = \"teapot\"\n");
        assert_eq!(s.background, [0; 3]);
        assert_eq!(s.camera.position, DEFAULT_CAMERA_POSITION);
        assert_eq!(s.camera.viewer, Viewer::Infinite);
        assert!(s.lights.is_empty());
        assert_eq!(s.objects[0].scale, 1.0);
        assert!(s.objects[0].fit && s.objects[0].built_in);
        assert_eq!(s.objects[0].material, None);
    }

    #[test]
    fn errors_name_the_key() {
        let obj = "[[objects]]\nmesh = \"teapot\"\n";
        let cases = [
            ("colour = 1\n", "colour: unknown key"),
            (
                "background = [0, 0, 256]\n",
                "background: expected three whole",
            ),
            (
                "[camera]\nfov_y = 0.5\n",
                "camera.fov_y: 0.5 is out of range",
            ),
            (
                "[camera]\nnear = 1.0\nfar = 0.5\n",
                "camera.far: must be beyond",
            ),
            (
                "[camera]\nnear = 0.001\n",
                "camera.near: 0.001 is out of range",
            ),
            ("[camera]\nviewer = \"near\"\n", "camera.viewer: 'near'"),
            ("[camera]\nzoom = 2\n", "camera.zoom: unknown key"),
            (
                "[camera]\ntarget = [0, 0, 3.3]\n",
                "camera.target: must differ",
            ),
            ("[[lights]]\ntype = \"area\"\n", "lights[0].type: 'area'"),
            (
                "[[lights]]\ndirection = [1, 0, 0]\n",
                "lights[0].type: missing",
            ),
            (
                "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n",
                "lights[0].direction: a direction must not be zero",
            ),
            (
                "[[lights]]\ntype = \"directional\"\ndirection = [1, 0, 0]\nintensity = [1, 1, 17]\n",
                "lights[0].intensity: each component",
            ),
            (
                "[[lights]]\ntype = \"point\"\nposition = [1, 0, 0]\nattenuation = [0, 0, 0]\n",
                "lights[0].attenuation: a, b and c of 1 / (a + b d + c d^2) must not all be zero",
            ),
            (
                "[[lights]]\ntype = \"point\"\nposition = [1, 0, 0]\nattenuation = [0, 1, 0]\n",
                "lights[0].attenuation: a of 1 / (a + b d + c d^2) must be above 0",
            ),
            (
                "[[lights]]\ntype = \"point\"\nposition = [1, 0, 0]\nattenuation = [0.001, 100, 0]\n",
                "lights[0].attenuation: b / a and c / a",
            ),
            (
                "[[lights]]\ntype = \"point\"\nposition = [1, 0, 0]\nintensity = [4, 4, 4]\nattenuation = [0.2, 0, 1]\n",
                "lights[0].attenuation: the light at d = 0, intensity / a, is 20; at most 16",
            ),
            (
                "[[lights]]\ntype = \"point\"\nposition = [1, 0, 0]\nintensity = [1, -1, 1]\n",
                "lights[0].intensity: each component must be within 0..=16",
            ),
            (
                "[[lights]]\ntype = \"point\"\nposition = [1, 0, 0]\ndirection = [1, 0, 0]\n",
                "lights[0].direction: unknown key",
            ),
            (
                "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner = 40\nouter = 30\n",
                "lights[0].inner: 40 is beyond lights[0].outer (30)",
            ),
            (
                "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner = 10\nouter = 100\n",
                "lights[0].outer: 100 is out of range",
            ),
            (
                "[[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nouter = 30\n",
                "lights[0].inner: missing",
            ),
        ];
        for (text, message) in cases {
            let e = parse_err(&format!("{text}{obj}"));
            assert!(e.starts_with("t.toml: "), "{e}");
            assert!(e.contains(message), "{text:?}: {e}");
        }
        let cases = [
            ("", "objects: missing"),
            ("objects = []\n", "objects: at least one"),
            ("[[objects]]\nfit = true\n", "objects[0].mesh: missing"),
            (
                "[[objects]]\nmesh = 3\n",
                "objects[0].mesh: expected a string",
            ),
            (
                "[[objects]]\nmesh = \"teapot\"\nscale = 0\n",
                "objects[0].scale: 0 is out",
            ),
            (
                "[[objects]]\nmesh = \"teapot\"\nrotation = [0, 1]\n",
                "objects[0].rotation: expected an array of three numbers",
            ),
            (
                "[[objects]]\nmesh = \"teapot\"\nmaterial = { ks = -1 }\n",
                "objects[0].material.ks: -1 is out of range",
            ),
            (
                "[[objects]]\nmesh = \"teapot\"\nmaterial = { shininess = 1.5 }\n",
                "objects[0].material.shininess: expected a whole number within 1..=2048",
            ),
            (
                "[[objects]]\nmesh = \"teapot\"\nmaterial = { colour = [1, 1, 1] }\n",
                "objects[0].material.colour: unknown key",
            ),
            (
                "[[objects]]\nmesh = \"teapot\"\nposition = [0, nan, 0]\n",
                "objects[0].position[1]: expected a finite number",
            ),
            ("x = [\n", "not valid TOML at line"),
        ];
        for (text, message) in cases {
            let e = parse_err(text);
            assert!(e.contains(message), "{text:?}: {e}");
        }
    }

    #[test]
    fn point_spot_and_local_map_to_view_space() {
        let s = parse_ok(
            "[camera]\nviewer = \"local\"\n\
             [[lights]]\ntype = \"point\"\nposition = [1, 2, 1]\nattenuation = [1, 0, 0.1]\n\
             [[lights]]\ntype = \"directional\"\ndirection = [0, 1, 0]\n\
             [[lights]]\ntype = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner = 20\nouter = 30\nintensity = [2, 1, 1]\n\
             [[objects]]\nmesh = \"teapot\"\n",
        );
        assert_eq!(s.camera.viewer, Viewer::Local);
        assert_eq!(s.viewer(), CoreViewer::Local);
        // The default camera at [0, 0, 3.3] has no rotation: positions move
        // by -eye, directions stay.
        let eye = [0.0, 0.0, 3.0];
        let l = s.lighting(eye, &look_at(eye, [0.0; 3])).unwrap();
        assert_eq!(l.viewer(), CoreViewer::Local);
        assert_eq!(l.lights().len(), 1);
        assert_eq!(l.lights()[0].direction, [0.0, 1.0, 0.0]);
        let close = |a: [f32; 3], b: [f32; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
        let Light::Point(p) = l.local_lights()[0] else {
            panic!("{l:?}")
        };
        assert!(close(p.position, [1.0, 2.0, -2.0]), "{p:?}");
        assert_eq!(p.attenuation, [1.0, 0.0, 0.1]);
        let Light::Spot(spot) = l.local_lights()[1] else {
            panic!("{l:?}")
        };
        assert!(close(spot.position, [0.0, 2.0, -3.0]), "{spot:?}");
        assert!(close(spot.direction, [0.0, -1.0, 0.0]), "{spot:?}");
        assert_eq!(
            (spot.inner, spot.outer, spot.intensity),
            (20.0, 30.0, [2.0, 1.0, 1.0])
        );
        // The core numbers the directional light first.
        assert_eq!((s.light_key(0), s.light_key(1), s.light_key(2)), (1, 0, 2));
        // From +x looking at the origin, the view turns with the camera:
        // the spot above the origin is 3 ahead and 2 up, still pointing down.
        let eye = [3.0, 0.0, 0.0];
        let l = s.lighting(eye, &look_at(eye, [0.0; 3])).unwrap();
        let Light::Spot(spot) = l.local_lights()[1] else {
            panic!("{l:?}")
        };
        assert!(close(spot.position, [0.0, 2.0, -3.0]), "{spot:?}");
        assert!(close(spot.direction, [0.0, -1.0, 0.0]), "{spot:?}");
        let Light::Point(p) = l.local_lights()[0] else {
            panic!("{l:?}")
        };
        // [1, 2, 1] - eye = [-2, 2, 1]: 2 ahead, 2 up, 1 to the left
        // (+z is on the camera's left).
        assert!(close(p.position, [-1.0, 2.0, -2.0]), "{p:?}");
        // Too far from the camera for the core.
        let e = s
            .lighting([5000.0, 0.0, 0.0], &look_at([5000.0, 0.0, 0.0], [0.0; 3]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.toml: lights[0].position: more than 4096"),
            "{e}"
        );
    }

    #[test]
    fn the_camera_looks_at_its_target() {
        let view = look_at([0.0, 0.0, 3.0], [0.0; 3]);
        // The default camera is the core's: no rotation.
        for (i, row) in view.iter().enumerate() {
            for (j, c) in row.iter().enumerate() {
                assert!((c - f64::from(u8::from(i == j))).abs() < 1e-12);
            }
        }
        let view = look_at([3.0, 0.0, 0.0], [0.0; 3]);
        // The target is straight ahead, down -z.
        let ahead = apply(&view, sub([0.0; 3], [3.0, 0.0, 0.0]));
        assert!((ahead[2] + 3.0).abs() < 1e-12 && ahead[0].abs() < 1e-12);
        // Straight down works too.
        let view = look_at([0.0, 5.0, 0.0], [0.0; 3]);
        let ahead = apply(&view, [0.0, -5.0, 0.0]);
        assert!((ahead[2] + 5.0).abs() < 1e-12);
    }

    #[test]
    fn frames_orbit_the_target() {
        let mut s = parse_ok(
            "[camera]\nposition = [1, 2, 3]\ntarget = [1, 0, 0]\n[[objects]]\nmesh = \"teapot\"\n",
        );
        let quarter = s.eye(1, 4);
        assert!((quarter[0] - 4.0).abs() < 1e-12 && quarter[1] == 2.0 && quarter[2].abs() < 1e-12);
        s.camera.position = [0.0, 0.0, 3.0];
        assert_eq!(s.eye(0, 1), [0.0, 0.0, 3.0]);
    }
}
