//! What the live window shows, apart from SDL (so it is tested without a
//! display): what it shows ([`Subject`]: a mesh on the turntable, or a
//! scene whose camera orbits its target), the frame in the chosen view, the
//! light the arrow keys move, the status lines that name every counter, and
//! the key legend, which `--help` repeats.

use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, Point};
use embedded_graphics_simulator::SimulatorDisplay;
use glisten::math::pow::MAX_SHININESS;
use glisten::setup::{Lighting, Material};
use glisten::{Mesh, OutputColor, ShadingMode, Stats, TierTint};

use crate::Error;
use crate::meshes::MaterialRange;
use crate::run::{Renderer, compare, diff_image, new_display};
use crate::scene::{LightSpec, SceneRenderer};
use crate::stage::Stage;

/// Frames per turn of the window's turntable, and of its orbit of a
/// scene's camera.
pub const TURN_FRAMES: u32 = 180;

/// How far one press of an arrow key turns the light, degrees.
pub const LIGHT_STEP_DEGREES: f64 = 15.0;

/// The most a light is raised above (or lowered below) the horizontal,
/// radians: short of straight up or down, where left and right would mean
/// nothing.
pub const MAX_ELEVATION: f64 = 1.5;

/// An arrow key: which way the light moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turn {
    /// About the vertical axis, to the left (seen from the front).
    Left,
    /// About the vertical axis, to the right.
    Right,
    /// Up, towards +y.
    Up,
    /// Down, away from +y.
    Down,
}

/// `v` rotated about the unit `axis` by `angle` radians (Rodrigues).
fn rotate(v: [f64; 3], axis: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let [kx, ky, kz] = axis;
    let kv = [
        ky * v[2] - kz * v[1],
        kz * v[0] - kx * v[2],
        kx * v[1] - ky * v[0],
    ];
    let kd = kx * v[0] + ky * v[1] + kz * v[2];
    std::array::from_fn(|i| v[i] * c + kv[i] * s + axis[i] * kd * (1.0 - c))
}

/// The rotation (a unit axis and an angle) that `turn` applies to the
/// vector `v` from the centre it turns about: left and right by
/// [`LIGHT_STEP_DEGREES`] about the vertical axis, up and down by as much
/// towards or away from +y about the horizontal axis across `v`, stopping
/// at [`MAX_ELEVATION`]. Both keep `v`'s length.
pub fn turn_rotation(v: [f64; 3], turn: Turn) -> ([f64; 3], f64) {
    let step = LIGHT_STEP_DEGREES.to_radians();
    match turn {
        // Seen from +z, a positive angle about +y turns +z towards +x.
        Turn::Left => ([0.0, 1.0, 0.0], -step),
        Turn::Right => ([0.0, 1.0, 0.0], step),
        Turn::Up | Turn::Down => {
            let horizontal = v[0].hypot(v[2]);
            let elevation = v[1].atan2(horizontal);
            let wanted = elevation + if turn == Turn::Up { step } else { -step };
            let angle = wanted.clamp(-MAX_ELEVATION, MAX_ELEVATION) - elevation;
            // The axis v x +y raises v by a positive angle; straight up or
            // down, any horizontal axis does.
            let axis = if horizontal > 1e-12 {
                [-v[2] / horizontal, 0.0, v[0] / horizontal]
            } else {
                [-1.0, 0.0, 0.0]
            };
            (axis, angle)
        }
    }
}

/// The direction `d` turned as `turn` says ([`turn_rotation`]).
pub fn turn_direction(d: [f64; 3], turn: Turn) -> [f64; 3] {
    let (axis, angle) = turn_rotation(d, turn);
    rotate(d, axis, angle)
}

/// A scene's light turned as `turn` says about the camera's `target`: a
/// directional light's direction turns ([`turn_direction`]); a point or
/// spot light's position orbits `target`, keeping its distance from it
/// (and, left and right, its height), and a spot's direction turns with it,
/// so it points at the same place relative to the target.
pub fn turn_light(light: &LightSpec, target: [f64; 3], turn: Turn) -> LightSpec {
    let mut light = *light;
    let orbit = |position: &mut [f64; 3]| {
        let offset: [f64; 3] = std::array::from_fn(|i| position[i] - target[i]);
        let (axis, angle) = turn_rotation(offset, turn);
        let moved = rotate(offset, axis, angle);
        *position = std::array::from_fn(|i| target[i] + moved[i]);
        (axis, angle)
    };
    match &mut light {
        LightSpec::Directional { direction, .. } => *direction = turn_direction(*direction, turn),
        LightSpec::Point { position, .. } => {
            orbit(position);
        }
        LightSpec::Spot {
            position,
            direction,
            ..
        } => {
            let (axis, angle) = orbit(position);
            *direction = rotate(*direction, axis, angle);
        }
    }
    light
}

fn triple(v: [f64; 3]) -> String {
    // -0.00 reads as 0.00.
    let c = |x: f64| if x.abs() < 0.005 { 0.0 } else { x };
    format!("[{:.2}, {:.2}, {:.2}]", c(v[0]), c(v[1]), c(v[2]))
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let len = v.iter().map(|c| c * c).sum::<f64>().sqrt();
    if len > 0.0 { v.map(|c| c / len) } else { v }
}

/// A status line of a scene's light `index`: where a point or spot light
/// is, towards where a directional light is (a unit vector), world space.
pub fn light_text(index: usize, light: &LightSpec) -> String {
    match light {
        LightSpec::Directional { direction, .. } => {
            format!(
                "light {index} directional towards {}",
                triple(unit(*direction))
            )
        }
        LightSpec::Point { position, .. } => {
            format!("light {index} point at {}", triple(*position))
        }
        LightSpec::Spot { position, .. } => {
            format!("light {index} spot at {}", triple(*position))
        }
    }
}

/// `line` cut to [`STATUS_COLUMNS`] characters (with an ellipsis).
fn fit(line: String) -> String {
    if line.chars().count() <= STATUS_COLUMNS {
        line
    } else {
        let mut cut: String = line.chars().take(STATUS_COLUMNS - 3).collect();
        cut.push_str("...");
        cut
    }
}

/// What the window shows: a mesh on the turntable (the options' material,
/// lights and camera, the arrows turning the first light's view-space
/// direction), or a scene through the same [`SceneRenderer`] as
/// `--scene` headless, its camera orbiting its target as `--frames` does
/// (the arrows moving the scene's first light). Frame `frame` of
/// [`TURN_FRAMES`] is the turntable's or the orbit's.
#[derive(Debug)]
pub enum Subject<'m, C: OutputColor> {
    /// A mesh, as without `--scene`.
    Mesh {
        /// The mesh.
        mesh: Mesh<'m>,
        /// Its material, lights and camera, with `frames` the turntable's
        /// (boxed: a stage is large beside a scene's renderer).
        stage: Box<Stage>,
        /// Its renderer.
        renderer: Renderer<'m, C>,
    },
    /// A scene file or built-in scene.
    Scene(SceneRenderer<'m, C>),
}

impl<'m, C: OutputColor + RgbColor + From<Rgb888>> Subject<'m, C> {
    /// A mesh with its material ranges `materials`, seen as `stage` says,
    /// in bands of `band` rows; the turntable turns in [`TURN_FRAMES`].
    pub fn mesh(
        mesh: Mesh<'m>,
        materials: &[MaterialRange],
        stage: &Stage,
        band: Option<u16>,
    ) -> Result<Self, Error> {
        let mut stage = stage.clone();
        stage.frames = TURN_FRAMES;
        let renderer = Renderer::with_materials(mesh, materials, &stage, band)?;
        Ok(Self::Mesh {
            mesh,
            stage: Box::new(stage),
            renderer,
        })
    }

    /// A blank display of the image's size.
    pub fn new_display(&self) -> SimulatorDisplay<C> {
        match self {
            Self::Mesh { stage, .. } => new_display(stage),
            Self::Scene(renderer) => renderer.new_display(),
        }
    }

    /// Renders frame `frame` of [`TURN_FRAMES`] in `mode`, with `tint` the
    /// tier overlay, into `display`.
    pub fn render(
        &mut self,
        frame: u32,
        mode: ShadingMode,
        tint: Option<TierTint<C>>,
        display: &mut SimulatorDisplay<C>,
    ) -> Result<Stats, Error> {
        match self {
            Self::Mesh {
                mesh,
                stage,
                renderer,
            } => renderer.render(&stage.pose(mesh, frame), mode, tint, display),
            Self::Scene(renderer) => {
                renderer.render_tinted(frame, TURN_FRAMES, mode, tint, display)
            }
        }
    }

    /// The shininess the `+` and `-` keys change: the mesh's material's;
    /// `None` for a scene, whose objects each have their own.
    pub fn shininess(&self) -> Option<u16> {
        match self {
            Self::Mesh { stage, .. } => Some(stage.material.shininess),
            Self::Scene(_) => None,
        }
    }

    /// Doubles the shininess (`up`) or halves it, within 1..=2048; a scene
    /// keeps its materials.
    pub fn change_shininess(&mut self, up: bool) -> Result<(), Error> {
        let Self::Mesh {
            stage, renderer, ..
        } = self
        else {
            return Ok(());
        };
        let n = stage.material.shininess;
        stage.material = Material {
            shininess: if up {
                n.saturating_mul(2).min(MAX_SHININESS)
            } else {
                (n / 2).max(1)
            },
            ..stage.material
        };
        renderer.reshade(stage)
    }

    /// Moves the first light as `turn` says (a scene's: [`turn_light`]
    /// about the camera's target, checked by [`SceneRenderer::set_light`];
    /// a mesh's: its direction, [`turn_direction`]). A move the scene
    /// refuses leaves the light where it was: the error, one line.
    pub fn move_light(&mut self, turn: Turn) -> Result<(), Error> {
        match self {
            Self::Mesh {
                stage, renderer, ..
            } => {
                let mut lights = stage.lighting.lights().to_vec();
                let Some(first) = lights.first_mut() else {
                    return Ok(());
                };
                first.direction =
                    turn_direction(first.direction.map(f64::from), turn).map(|c| c as f32);
                let mut lighting =
                    Lighting::new(stage.lighting.ambient).with_viewer(stage.lighting.viewer());
                for light in lights {
                    lighting = lighting
                        .with_light(light)
                        .map_err(|e| Error::Internal(e.to_string()))?;
                }
                stage.lighting = lighting;
                renderer.reshade(stage)
            }
            Self::Scene(renderer) => {
                let spec = renderer.spec();
                let Some(first) = spec.lights.first() else {
                    return Err(Error::input(
                        "the demo light is fixed to the camera: the scene has no [[lights]]",
                    ));
                };
                let moved = turn_light(first, spec.camera.target, turn);
                renderer.set_light(0, moved, TURN_FRAMES)
            }
        }
    }

    /// The status line of the first light: a mesh's view-space direction,
    /// a scene's world-space position or direction ([`light_text`]).
    pub fn light_line(&self) -> String {
        let line = match self {
            Self::Mesh { stage, .. } => match stage.lighting.lights().first() {
                Some(l) => format!(
                    "light 0 towards {} (view)",
                    triple(unit(l.direction.map(f64::from)))
                ),
                None => "no light".to_string(),
            },
            Self::Scene(renderer) => match renderer.spec().lights.first() {
                Some(light) => light_text(0, light),
                None => "the demo light, fixed to the camera".to_string(),
            },
        };
        fit(line)
    }
}

/// The window's keys and what they do: the on-screen legend, the `--help`
/// text of `--window` and the `window` module's handler follow this table.
pub const KEYS: [(&str, &str); 7] = [
    (
        "1-5 or b l c a p",
        "mode: blinn, lambert, cutoff, adaptive, paper",
    ),
    (
        "+ - (or ] [)",
        "shininess times 2, divided by 2 (a mesh; a scene keeps its materials)",
    ),
    (
        "arrows",
        "move the first light, 15 degrees a press: left/right about the vertical axis, up/down towards or away from it (a scene's point or spot light orbits the camera's target at its distance)",
    ),
    (
        "o",
        "overlay: tint each tier, Phong-Blinn cyan, Phong-Lambert magenta, Gouraud yellow",
    ),
    ("d", "difference against blinn mode, amplified"),
    ("space", "pause or resume the turntable (a scene's orbit)"),
    ("q, Escape", "quit"),
];

/// The `--help` text of `--window`, with every key of [`KEYS`].
pub fn window_help() -> String {
    let keys: Vec<String> = KEYS
        .iter()
        .map(|(k, what)| format!("{k}: {what}"))
        .collect();
    format!(
        "Show a live turntable in a window instead (needs the `window` cargo feature and \
         libsdl2-dev), with the counters and a key legend under it; with --scene, the scene, \
         its camera orbiting its target. Keys: {}.",
        keys.join("; ")
    )
}

/// The on-screen key legend: one line, drawn in the 4x6 font so that it
/// fits [`LEGEND_PIXELS`].
pub const LEGEND: &str = "keys: 1-5/b l c a p mode, + - ] [ shininess, arrows move light, o tiers, d diff, space pause, q quit";

/// The least width of the status panel, pixels: the status lines in the
/// 6x10 font ([`STATUS_COLUMNS`] characters) and the legend in the 4x6 one.
pub const LEGEND_PIXELS: usize = {
    let (status, legend) = (6 * STATUS_COLUMNS + 4, 4 * LEGEND.len() + 4);
    if status > legend { status } else { legend }
};

/// What the keys select.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct View {
    /// The shading mode.
    pub mode: ShadingMode,
    /// The shininess shown on screen; `None` for a scene (each object has
    /// its own).
    pub shininess: Option<u16>,
    /// Tint each triangle in its tier's colour ([`OVERLAY`]).
    pub overlay: bool,
    /// Show the difference against blinn mode instead of the image.
    pub diff: bool,
}

/// One frame of the window.
#[derive(Debug)]
pub struct LiveFrame {
    /// What to show: the image (tinted with the overlay), or the amplified
    /// difference between the shaded image and blinn mode.
    pub view: SimulatorDisplay<Rgb888>,
    /// The counters of the chosen mode.
    pub stats: Stats,
    /// With the difference view, the largest channel difference (LSBs)
    /// between the shaded image (never the overlay) and blinn mode.
    pub max_diff: Option<u32>,
}

/// The overlay's colours: cyan for Phong-Blinn, magenta for Phong-Lambert,
/// yellow for Gouraud, as the key table and the status line say.
pub const OVERLAY: &str = "overlay: cyan Blinn, magenta Lambert, yellow Gouraud";

/// Renders frame `frame` of `subject` as `view` asks, with `overlay` the
/// tier tints of the overlay ([`TierTint::CMY`] in the window). The
/// difference view always compares the shaded image, without the overlay's
/// tint, so it shows what the mode changes in the picture.
pub fn render_frame<C>(
    subject: &mut Subject<'_, C>,
    frame: u32,
    view: View,
    overlay: TierTint<C>,
    image: &mut SimulatorDisplay<C>,
    reference: &mut SimulatorDisplay<C>,
) -> Result<LiveFrame, Error>
where
    C: OutputColor + RgbColor + Into<Rgb888> + From<Rgb888>,
{
    let tint = (view.overlay && !view.diff).then_some(overlay);
    let stats = subject.render(frame, view.mode, tint, image)?;
    if !view.diff {
        return Ok(LiveFrame {
            view: to_rgb888(image),
            stats,
            max_diff: None,
        });
    }
    subject.render(frame, ShadingMode::Blinn, None, reference)?;
    Ok(LiveFrame {
        view: diff_image(image, reference),
        stats,
        max_diff: Some(compare(image, reference).0),
    })
}

/// The image in Rgb888.
pub fn to_rgb888<C: RgbColor + Into<Rgb888>>(
    image: &SimulatorDisplay<C>,
) -> SimulatorDisplay<Rgb888> {
    let size = image.size();
    let mut out = SimulatorDisplay::with_default_color(size, Rgb888::BLACK);
    let pixels = (0..size.height as i32)
        .flat_map(|y| (0..size.width as i32).map(move |x| Point::new(x, y)))
        .map(|p| embedded_graphics::Pixel(p, image.get_pixel(p).into()));
    // Inside the display's bounds: cannot fail.
    let _ = out.draw_iter(pixels);
    out
}

/// The status lines under the image: mode and view; the specular terms,
/// each number named; the triangles by class; the frame time; `light`, the
/// first light ([`Subject::light_line`], or for a while after a refused
/// move, why); with the overlay on, its colours ([`OVERLAY`]). The
/// [`LEGEND`] goes under them. Each line is at most [`STATUS_COLUMNS`]
/// characters (a longer `light` is cut).
pub fn status_lines(
    view: View,
    frame: &LiveFrame,
    seconds: f64,
    light: &str,
) -> [String; STATUS_LINES] {
    let s = &frame.stats;
    let pairs = s.specular_evaluated + s.specular_skipped;
    let skipped = if pairs > 0 {
        100.0 * f64::from(s.specular_skipped) / f64::from(pairs)
    } else {
        0.0
    };
    let mut first = match view.shininess {
        Some(n) => format!("{} n={n}", view.mode.name()),
        None => view.mode.name().to_string(),
    };
    if view.overlay {
        first.push_str(if view.diff {
            ", overlay off in diff"
        } else {
            ", overlay"
        });
    }
    if let Some(d) = frame.max_diff {
        first.push_str(&format!(", diff vs blinn <= {d}"));
    }
    [
        first,
        format!(
            "specular terms: {} evaluated, {} skipped ({skipped:.1}%)",
            s.specular_evaluated, s.specular_skipped
        ),
        format!(
            "triangles: {} Blinn, {} Lambert ({} Gouraud)",
            s.triangles_blinn, s.triangles_lambert, s.triangles_gouraud
        ),
        format!("frame time: {:.2} ms", seconds * 1000.0),
        fit(light.to_string()),
        if view.overlay && !view.diff {
            OVERLAY.to_string()
        } else {
            String::new()
        },
    ]
}

/// The status lines: [`status_lines`].
pub const STATUS_LINES: usize = 6;

/// The widest status line can be this long (characters).
pub const STATUS_COLUMNS: usize = 60;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::new_display;
    use crate::stage::Stage;
    use embedded_graphics::pixelcolor::Rgb565;

    fn scene() -> Stage {
        let cli = crate::cli::Cli::try_parse_from(["glisten-sim", "--size", "64x64"]).unwrap();
        Stage::from_args(&cli.render).unwrap()
    }

    #[test]
    fn the_difference_view_compares_the_shaded_image_not_the_overlay() {
        let owned = crate::meshes::built_in("teapot:4").unwrap();
        let mesh = owned.mesh().unwrap();
        let scene = scene();
        let mut subject = Subject::<Rgb565>::mesh(mesh, &[], &scene, None).unwrap();
        let mut renderer = Renderer::<Rgb565>::new(mesh, &scene, None).unwrap();
        let (mut image, mut reference) = (new_display(&scene), new_display(&scene));
        let pose = scene.pose(&mesh, 0);
        let tint = TierTint::<Rgb565>::CMY;
        let view = View {
            mode: ShadingMode::Adaptive,
            shininess: Some(64),
            overlay: true,
            diff: true,
        };
        let frame = render_frame(&mut subject, 0, view, tint, &mut image, &mut reference).unwrap();
        assert!(frame.max_diff.unwrap() <= 1, "{:?}", frame.max_diff);
        // What the window did before: the tinted image against blinn.
        let mut tinted = new_display(&scene);
        renderer
            .render(&pose, ShadingMode::Adaptive, Some(tint), &mut tinted)
            .unwrap();
        assert!(compare(&tinted, &reference).0 > 1);
        // Without the difference view, the overlay is shown.
        let shown = render_frame(
            &mut subject,
            0,
            View {
                diff: false,
                ..view
            },
            tint,
            &mut image,
            &mut reference,
        )
        .unwrap();
        assert_eq!(compare(&shown.view, &to_rgb888(&tinted)), (0, 0));
    }

    #[test]
    fn status_lines_name_every_number_and_fit() {
        let mut stats = Stats::default();
        stats.specular_evaluated = 1750;
        stats.specular_skipped = 9351;
        stats.triangles_blinn = 12;
        stats.triangles_lambert = 300;
        stats.triangles_gouraud = 200;
        let mut frame = LiveFrame {
            view: SimulatorDisplay::new(embedded_graphics::prelude::Size::new(1, 1)),
            stats,
            max_diff: Some(255),
        };
        let view = View {
            mode: ShadingMode::Adaptive,
            shininess: Some(2048),
            overlay: true,
            diff: true,
        };
        let light = "light 0 point at [-30000.00, -30000.00, -30000.00]";
        let lines = status_lines(view, &frame, 0.00123, light);
        assert_eq!(
            lines[1],
            "specular terms: 1750 evaluated, 9351 skipped (84.2%)"
        );
        assert_eq!(lines[2], "triangles: 12 Blinn, 300 Lambert (200 Gouraud)");
        assert_eq!(
            lines[0],
            "adaptive n=2048, overlay off in diff, diff vs blinn <= 255"
        );
        assert_eq!(lines[3], "frame time: 1.23 ms");
        assert_eq!(lines[4], light);
        assert_eq!(lines[5], "", "no overlay in the difference view");
        for line in &lines {
            assert!(line.len() <= STATUS_COLUMNS, "{line}");
        }
        // With the overlay shown, its colours; the widest counts still fit.
        frame.max_diff = None;
        frame.stats.triangles_blinn = 65535;
        frame.stats.triangles_lambert = 65535;
        frame.stats.triangles_gouraud = 65535;
        let shown = View {
            diff: false,
            ..view
        };
        let long = "not moved: ".repeat(10);
        let lines = status_lines(shown, &frame, 0.00123, &long);
        assert_eq!(lines[0], "adaptive n=2048, overlay");
        assert!(lines[4].ends_with("..."), "a long light line is cut");
        assert_eq!(lines[5], OVERLAY);
        for line in &lines {
            assert!(line.len() <= STATUS_COLUMNS, "{line}");
        }
        // The legend names every key of the table.
        assert!(
            4 * LEGEND.len() + 4 <= LEGEND_PIXELS,
            "the legend fits the panel"
        );
        let legend = LEGEND;
        for token in [
            "1-5",
            "b l c a p",
            "+ -",
            "] [",
            "arrows move light",
            "o tiers",
            "d diff",
            "space",
            "q",
        ] {
            assert!(legend.contains(token), "{token}");
        }
    }

    /// A subject of the built-in scene `name` at 48x48, with its meshes.
    fn with_scene<R>(name: &str, f: impl FnOnce(&mut Subject<'_, Rgb565>) -> R) -> R {
        let spec = crate::scene::load(name).unwrap();
        let (loaded, _) = spec.load_meshes().unwrap();
        let viewport = glisten::Viewport::new(48, 48).unwrap();
        let renderer = SceneRenderer::<Rgb565>::new(&spec, &loaded, viewport, Some(16)).unwrap();
        f(&mut Subject::Scene(renderer))
    }

    fn first_light(subject: &Subject<'_, Rgb565>) -> LightSpec {
        match subject {
            Subject::Scene(r) => r.spec().lights[0],
            Subject::Mesh { .. } => panic!("a scene"),
        }
    }

    fn shot(subject: &mut Subject<'_, Rgb565>, frame: u32) -> SimulatorDisplay<Rgb565> {
        let mut image = subject.new_display();
        subject
            .render(frame, ShadingMode::Adaptive, None, &mut image)
            .unwrap();
        image
    }

    #[test]
    fn the_arrows_move_a_scenes_light_and_change_its_pixels() {
        for name in ["floor", "gems"] {
            with_scene(name, |subject| {
                assert_eq!(subject.shininess(), None);
                let before = shot(subject, 7);
                let mut light = first_light(subject);
                for turn in [Turn::Left, Turn::Right, Turn::Right, Turn::Up, Turn::Down] {
                    subject.move_light(turn).unwrap();
                    let moved = first_light(subject);
                    assert_ne!(moved, light, "{name} {turn:?}");
                    light = moved;
                    // Valid all along the orbit: every frame renders.
                    for frame in (0..TURN_FRAMES).step_by(30) {
                        shot(subject, frame);
                    }
                }
                // Right twice, left once, up and down: one step right of
                // where it was.
                let after = shot(subject, 7);
                let (max, differing) = compare(&before, &after);
                assert!(max > 0 && differing > 20, "{name}: {max} {differing}");
                // The same frame through the function the window calls.
                let view = View {
                    mode: ShadingMode::Adaptive,
                    shininess: None,
                    overlay: false,
                    diff: true,
                };
                let (mut image, mut reference) = (subject.new_display(), subject.new_display());
                let frame =
                    render_frame(subject, 7, view, TierTint::CMY, &mut image, &mut reference)
                        .unwrap();
                assert!(frame.max_diff.unwrap() <= 1, "{name}: {:?}", frame.max_diff);
                assert_eq!(compare(&image, &after), (0, 0));
            });
        }
    }

    #[test]
    fn a_scenes_status_names_its_light_and_follows_it() {
        with_scene("floor", |subject| {
            assert_eq!(subject.light_line(), "light 0 point at [-1.20, 1.60, 1.40]");
            subject.move_light(Turn::Right).unwrap();
            let line = subject.light_line();
            assert!(line.starts_with("light 0 point at ["), "{line}");
            assert!(
                line.contains(", 1.60, "),
                "left/right keeps the height: {line}"
            );
            assert_ne!(line, "light 0 point at [-1.20, 1.60, 1.40]");
            let lines = status_lines(
                View {
                    mode: ShadingMode::Blinn,
                    shininess: subject.shininess(),
                    overlay: false,
                    diff: false,
                },
                &LiveFrame {
                    view: SimulatorDisplay::new(embedded_graphics::prelude::Size::new(1, 1)),
                    stats: Stats::default(),
                    max_diff: None,
                },
                0.001,
                &line,
            );
            assert_eq!(lines[0], "blinn", "a scene has no one shininess");
            assert!(lines.iter().any(|l| l.contains("light 0 point at")));
        });
        with_scene("gems", |subject| {
            let line = subject.light_line();
            assert!(line.starts_with("light 0 directional towards ["), "{line}");
            subject.move_light(Turn::Up).unwrap();
            assert_ne!(subject.light_line(), line);
        });
    }

    #[test]
    fn a_light_moved_out_of_range_is_refused_and_stays() {
        // 4094 units from the target, 4090.7 from the camera: in range
        // where the camera starts, beyond 4096 on the far side of its orbit.
        let text = "[[lights]]\ntype = \"point\"\nposition = [0, 0, 4094]\n\
                    [[objects]]\nmesh = \"icosphere:1\"\n";
        let spec = crate::scene::parse(text, "far.toml", std::path::Path::new(".")).unwrap();
        let (loaded, _) = spec.load_meshes().unwrap();
        let viewport = glisten::Viewport::new(16, 16).unwrap();
        let mut renderer = SceneRenderer::<Rgb565>::new(&spec, &loaded, viewport, None).unwrap();
        let light = spec.lights[0];
        let e = renderer.set_light(0, light, TURN_FRAMES).unwrap_err();
        assert!(
            e.to_string()
                .contains("far.toml: lights[0].position: more than 4096"),
            "{e}"
        );
        let mut subject = Subject::Scene(renderer);
        let e = subject.move_light(Turn::Left).unwrap_err();
        assert!(matches!(e, Error::Input(_)), "{e:?}");
        assert_eq!(first_light(&subject), light, "the light stays");
        shot(&mut subject, 0);
        // Out of the scene file's range, or no direction: refused too.
        let Subject::Scene(renderer) = &mut subject else {
            unreachable!()
        };
        for bad in [
            LightSpec::Point {
                position: [0.0, 0.0, 40000.0],
                intensity: [1.0; 3],
                attenuation: [1.0, 0.0, 0.0],
            },
            LightSpec::Directional {
                direction: [0.0, f64::NAN, 0.0],
                intensity: [1.0; 3],
            },
        ] {
            assert!(renderer.set_light(0, bad, TURN_FRAMES).is_err(), "{bad:?}");
            assert!(renderer.set_light(1, light, TURN_FRAMES).is_err());
        }
        assert_eq!(renderer.spec().lights[0], light);
    }

    #[test]
    fn lights_turn_about_the_target() {
        let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
        let len = |v: [f64; 3]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
        let target = [1.0, 0.5, 0.0];
        let spot = LightSpec::Spot {
            position: [1.0, 2.5, 2.0],
            direction: [0.0, -1.0, -1.0],
            inner: 10.0,
            outer: 20.0,
            intensity: [1.0; 3],
            attenuation: [1.0, 0.0, 0.0],
        };
        let offset = |l: &LightSpec| match l {
            LightSpec::Spot { position, .. } | LightSpec::Point { position, .. } => {
                std::array::from_fn(|i| position[i] - target[i])
            }
            LightSpec::Directional { direction, .. } => *direction,
        };
        // The spot points at the target; after each turn it still does, at
        // the same distance.
        let mut light = spot;
        for turn in [Turn::Right, Turn::Up, Turn::Up, Turn::Left, Turn::Down] {
            light = turn_light(&light, target, turn);
            let o = offset(&light);
            assert!((len(o) - 8f64.sqrt()).abs() < 1e-9, "{turn:?}: {o:?}");
            let LightSpec::Spot { direction, .. } = light else {
                unreachable!()
            };
            let towards = o.map(|c| -c / len(o));
            let d = direction.map(|c| c / len(direction));
            assert!(close(towards, d), "{turn:?}: {d:?} {towards:?}");
        }
        // Right keeps the height and turns +z towards +x.
        let right = turn_light(&spot, target, Turn::Right);
        let o = offset(&right);
        assert!((o[1] - 2.0).abs() < 1e-9 && o[0] > 0.0, "{o:?}");
        // Up stops short of straight up.
        let mut up = spot;
        for _ in 0..20 {
            up = turn_light(&up, target, Turn::Up);
        }
        let o = offset(&up);
        let elevation = o[1].atan2(o[0].hypot(o[2]));
        assert!((elevation - MAX_ELEVATION).abs() < 1e-9, "{elevation}");
        // A directional light's direction turns, 15 degrees a press.
        let d = turn_direction([0.0, 0.0, 1.0], Turn::Up);
        let step = LIGHT_STEP_DEGREES.to_radians();
        assert!(close(d, [0.0, step.sin(), step.cos()]), "{d:?}");
        let d = turn_direction([0.0, 0.0, 1.0], Turn::Left);
        assert!(close(d, [-step.sin(), 0.0, step.cos()]), "{d:?}");
    }

    #[test]
    fn the_mesh_view_moves_its_light_and_shininess() {
        let owned = crate::meshes::built_in("teapot:4").unwrap();
        let mesh = owned.mesh().unwrap();
        let mut subject = Subject::<Rgb565>::mesh(mesh, &[], &scene(), None).unwrap();
        let before = shot(&mut subject, 0);
        let line = subject.light_line();
        assert!(line.starts_with("light 0 towards ["), "{line}");
        subject.move_light(Turn::Left).unwrap();
        assert_ne!(subject.light_line(), line);
        assert!(compare(&before, &shot(&mut subject, 0)).1 > 0);
        assert_eq!(subject.shininess(), Some(64));
        subject.change_shininess(true).unwrap();
        assert_eq!(subject.shininess(), Some(128));
        for _ in 0..20 {
            subject.change_shininess(false).unwrap();
        }
        assert_eq!(subject.shininess(), Some(1));
    }
}
