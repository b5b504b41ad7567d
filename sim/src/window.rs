//! The live window (cargo feature `window`, SDL2): a turntable of the model
//! with the counters, the frame time and a key legend on screen (the frame
//! and the lines come from [`crate::live`]).
//!
//! Keys (the table [`crate::live::KEYS`]):
//!
//! | key | does |
//! |---|---|
//! | `1`..`5` or `b` `l` `c` `a` `p` | mode: blinn, lambert, cutoff, adaptive, paper |
//! | `+` / `-` (also `]` / `[`) | shininess times 2 / divided by 2 (1..=2048) |
//! | arrows | move the (first) light: left/right about the vertical axis, up/down towards or away from it, 15 degrees a press |
//! | `o` | overlay: tint each triangle in its tier's colour, Phong-Blinn cyan, Phong-Lambert magenta, Gouraud yellow ([`glisten::TierTint::CMY`]) |
//! | `d` | diff view: the differences of the shaded image (never the overlay) against blinn mode, amplified (`run::diff_image`) |
//! | space | pause or resume the turntable |
//! | `q`, Escape | quit |

use std::time::Instant;

use embedded_graphics::mono_font::MonoTextStyle;
use embedded_graphics::mono_font::ascii::{FONT_4X6, FONT_6X10};
use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::{DrawTarget, Drawable, OriginDimensions, Point, Size};
use embedded_graphics::text::{Baseline, Text};
use embedded_graphics_simulator::sdl2::Keycode;
use embedded_graphics_simulator::{
    OutputSettingsBuilder, SimulatorDisplay, SimulatorEvent, Window,
};
use glisten::math::pow::MAX_SHININESS;
use glisten::setup::{DirectionalLight, Lighting, Material};
use glisten::{Mesh, OutputColor, ShadingMode, TierTint};

use crate::Error;
use crate::cli::RenderArgs;
use crate::live::{LEGEND, LEGEND_PIXELS, STATUS_LINES, View, render_frame, status_lines};
use crate::meshes::MaterialRange;
use crate::run::{Renderer, new_display};
use crate::stage::Stage;

/// Frames per turn of the turntable.
const TURN_FRAMES: u32 = 180;
/// Status lines under the image (the 6x10 font), then the key legend (4x6).
const LINES: usize = STATUS_LINES;
/// Height of the status panel, pixels.
const PANEL: u32 = 11 * LINES as u32 + 8 + 4;

/// What the keys change.
#[derive(Clone, Debug)]
struct State {
    mode: ShadingMode,
    shininess: u16,
    lights: Vec<DirectionalLight>,
    overlay: bool,
    diff: bool,
    paused: bool,
    frame: u32,
}

/// Opens the window and runs until it is closed, rendering `mesh` with its
/// material ranges `materials` (the shininess keys change the scene's
/// material, which the faces without a material of their own take).
pub fn run<C>(
    mesh: Mesh<'_>,
    materials: &[MaterialRange],
    scene: &Stage,
    args: &RenderArgs,
) -> Result<(), Error>
where
    C: OutputColor + RgbColor + Into<Rgb888> + From<Rgb888>,
{
    // SDL would panic without a display; on X11 and Wayland systems say so.
    let desktop = cfg!(all(unix, not(target_os = "macos")));
    if desktop
        && std::env::var_os("DISPLAY").is_none()
        && std::env::var_os("WAYLAND_DISPLAY").is_none()
    {
        return Err(Error::input(
            "--window needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set)",
        ));
    }
    let mut scene = scene.clone();
    scene.frames = TURN_FRAMES;
    let mut state = State {
        mode: args.mode,
        shininess: scene.material.shininess,
        lights: scene.lighting.lights().to_vec(),
        overlay: false,
        diff: false,
        paused: false,
        frame: 0,
    };
    let mut renderer = Renderer::<C>::with_materials(mesh, materials, &scene, args.band)?;
    let mut image = new_display::<C>(&scene);
    let mut reference = new_display::<C>(&scene);
    let (w, h) = (
        u32::from(scene.viewport.width()),
        u32::from(scene.viewport.height()),
    );
    // Wide enough for the status lines under a small image.
    let width = w.max(LEGEND_PIXELS as u32);
    let mut screen = SimulatorDisplay::<Rgb888>::new(Size::new(width, h + PANEL));
    let scale = if w <= 400 && h <= 300 { 2 } else { 1 };
    let settings = OutputSettingsBuilder::new().scale(scale).build();
    let mut window = Window::new("glisten", &settings);
    loop {
        let pose = scene.pose(&mesh, state.frame);
        let start = Instant::now();
        let view = View {
            mode: state.mode,
            shininess: state.shininess,
            overlay: state.overlay,
            diff: state.diff,
        };
        let frame = render_frame(
            &mut renderer,
            &pose,
            view,
            TierTint::CMY,
            &mut image,
            &mut reference,
        )?;
        let elapsed = start.elapsed();
        compose(
            &mut screen,
            &frame.view,
            &status_lines(view, &frame, elapsed.as_secs_f64()),
        );
        window.update(&screen);
        let mut changed_shading = false;
        for event in window.events() {
            match event {
                SimulatorEvent::Quit => return Ok(()),
                SimulatorEvent::KeyDown { keycode, .. } => match handle_key(&mut state, keycode) {
                    Key::Quit => return Ok(()),
                    Key::Shading => changed_shading = true,
                    Key::View | Key::None => {}
                },
                _ => {}
            }
        }
        if changed_shading {
            let material = Material {
                shininess: state.shininess,
                ..scene.material
            };
            let mut lighting = Lighting::new(scene.lighting.ambient);
            for light in &state.lights {
                lighting = lighting
                    .with_light(*light)
                    .map_err(|e| Error::Internal(e.to_string()))?;
            }
            scene.material = material;
            scene.lighting = lighting;
            renderer.reshade(&scene)?;
        }
        if !state.paused {
            state.frame = (state.frame + 1) % TURN_FRAMES;
        }
    }
}

/// What a key press changed.
enum Key {
    None,
    Quit,
    /// The mode, overlay, diff view or pause.
    View,
    /// The material or the lights.
    Shading,
}

fn handle_key(state: &mut State, key: Keycode) -> Key {
    let mode = match key {
        Keycode::Num1 | Keycode::B => Some(ShadingMode::Blinn),
        Keycode::Num2 | Keycode::L => Some(ShadingMode::Lambert),
        Keycode::Num3 | Keycode::C => Some(ShadingMode::Cutoff),
        Keycode::Num4 | Keycode::A => Some(ShadingMode::Adaptive),
        Keycode::Num5 | Keycode::P => Some(ShadingMode::Paper),
        _ => None,
    };
    if let Some(mode) = mode {
        state.mode = mode;
        return Key::View;
    }
    match key {
        Keycode::Q | Keycode::Escape => Key::Quit,
        Keycode::O => {
            state.overlay = !state.overlay;
            Key::View
        }
        Keycode::D => {
            state.diff = !state.diff;
            Key::View
        }
        Keycode::Space => {
            state.paused = !state.paused;
            Key::View
        }
        Keycode::Equals | Keycode::Plus | Keycode::KpPlus | Keycode::RightBracket => {
            state.shininess = state.shininess.saturating_mul(2).min(MAX_SHININESS);
            Key::Shading
        }
        Keycode::Minus | Keycode::KpMinus | Keycode::LeftBracket => {
            state.shininess = (state.shininess / 2).max(1);
            Key::Shading
        }
        Keycode::Left | Keycode::Right | Keycode::Up | Keycode::Down => {
            let step = 15f32.to_radians();
            if let Some(light) = state.lights.first_mut() {
                light.direction = match key {
                    Keycode::Left => rotate_about_y(light.direction, -step),
                    Keycode::Right => rotate_about_y(light.direction, step),
                    Keycode::Up => tilt(light.direction, step),
                    _ => tilt(light.direction, -step),
                };
            }
            Key::Shading
        }
        _ => Key::None,
    }
}

/// `d` turned by `angle` about the vertical axis (positive: to the right,
/// seen from the viewer).
fn rotate_about_y(d: [f32; 3], angle: f32) -> [f32; 3] {
    let (s, c) = angle.sin_cos();
    [d[0] * c + d[2] * s, d[1], -d[0] * s + d[2] * c]
}

/// `d` tilted by `angle` towards +y (negative: away), stopping short of
/// straight up or down.
fn tilt(d: [f32; 3], angle: f32) -> [f32; 3] {
    let horizontal = (d[0] * d[0] + d[2] * d[2]).sqrt();
    let elevation = (d[1].atan2(horizontal) + angle).clamp(-1.5, 1.5);
    let (az_s, az_c) = if horizontal > 0.0 {
        (d[0] / horizontal, d[2] / horizontal)
    } else {
        (0.0, 1.0)
    };
    let (s, c) = elevation.sin_cos();
    [c * az_s, s, c * az_c]
}

/// The image above the status panel.
fn compose(
    screen: &mut SimulatorDisplay<Rgb888>,
    view: &SimulatorDisplay<Rgb888>,
    lines: &[String; LINES],
) {
    let _ = screen.clear(Rgb888::new(24, 24, 32));
    let size = view.size();
    let pixels = (0..size.height as i32)
        .flat_map(|y| (0..size.width as i32).map(move |x| Point::new(x, y)))
        .map(|p| embedded_graphics::Pixel(p, view.get_pixel(p)));
    let _ = screen.draw_iter(pixels);
    let style = MonoTextStyle::new(&FONT_6X10, Rgb888::new(230, 230, 230));
    for (k, line) in lines.iter().enumerate() {
        let y = size.height as i32 + 2 + 11 * k as i32;
        let _ = Text::with_baseline(line, Point::new(2, y), style, Baseline::Top).draw(screen);
    }
    let small = MonoTextStyle::new(&FONT_4X6, Rgb888::new(170, 170, 190));
    let y = size.height as i32 + 4 + 11 * LINES as i32;
    let _ = Text::with_baseline(LEGEND, Point::new(2, y), small, Baseline::Top).draw(screen);
}
