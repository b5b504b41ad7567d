//! The live window (cargo feature `window`, SDL2): a turntable of the model,
//! or a scene whose camera orbits its target ([`crate::live::Subject`]),
//! with the counters, the frame time, the first light and a key legend on
//! screen (the frame and the lines come from [`crate::live`]).
//!
//! Keys (the table [`crate::live::KEYS`]):
//!
//! | key | does |
//! |---|---|
//! | `1`..`5` or `b` `l` `c` `a` `p` | mode: blinn, lambert, cutoff, adaptive, paper |
//! | `+` / `-` (also `]` / `[`) | shininess times 2 / divided by 2 (1..=2048; a mesh: a scene keeps its objects' materials) |
//! | arrows | move the first light, 15 degrees a press: left/right about the vertical axis, up/down towards or away from it (a mesh's: its direction, in view space; a scene's directional light: its direction, world space; a scene's point or spot light: its position orbits the camera's target at its distance, a spot's direction turning with it) |
//! | `o` | overlay: tint each triangle in its tier's colour, Phong-Blinn cyan, Phong-Lambert magenta, Gouraud yellow ([`glisten::TierTint::CMY`]) |
//! | `d` | diff view: the differences of the shaded image (never the overlay) against blinn mode, amplified (`run::diff_image`) |
//! | space | pause or resume the turntable (or a scene's orbit) |
//! | `q`, Escape | quit |

use std::time::{Duration, Instant};

use embedded_graphics::mono_font::MonoTextStyle;
use embedded_graphics::mono_font::ascii::{FONT_4X6, FONT_6X10};
use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::{DrawTarget, Drawable, OriginDimensions, Point, Size};
use embedded_graphics::text::{Baseline, Text};
use embedded_graphics_simulator::sdl2::Keycode;
use embedded_graphics_simulator::{
    OutputSettingsBuilder, SimulatorDisplay, SimulatorEvent, Window,
};
use glisten::{OutputColor, ShadingMode, TierTint};

use crate::Error;
use crate::cli::RenderArgs;
use crate::live::{
    LEGEND, LEGEND_PIXELS, STATUS_LINES, Subject, TURN_FRAMES, Turn, View, render_frame,
    status_lines,
};

/// Status lines under the image (the 6x10 font), then the key legend (4x6).
const LINES: usize = STATUS_LINES;
/// Height of the status panel, pixels.
const PANEL: u32 = 11 * LINES as u32 + 8 + 4;
/// How long the status line shows why a light was not moved.
const NOTE_TIME: Duration = Duration::from_secs(3);

/// What the keys change in the view (the subject keeps the material and
/// the lights).
#[derive(Clone, Debug)]
struct State {
    mode: ShadingMode,
    overlay: bool,
    diff: bool,
    paused: bool,
    frame: u32,
}

/// Opens the window and runs until it is closed, showing `subject` (a mesh
/// or a scene) in `args`'s mode.
pub fn run<C>(mut subject: Subject<'_, C>, args: &RenderArgs) -> Result<(), Error>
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
    let mut state = State {
        mode: args.mode,
        overlay: false,
        diff: false,
        paused: false,
        frame: 0,
    };
    let mut image = subject.new_display();
    let mut reference = subject.new_display();
    let size = image.size();
    let (w, h) = (size.width, size.height);
    // Wide enough for the status lines under a small image.
    let width = w.max(LEGEND_PIXELS as u32);
    let mut screen = SimulatorDisplay::<Rgb888>::new(Size::new(width, h + PANEL));
    let scale = if w <= 400 && h <= 300 { 2 } else { 1 };
    let settings = OutputSettingsBuilder::new().scale(scale).build();
    let mut window = Window::new("glisten", &settings);
    // Why the last light move was refused, until when it is shown.
    let mut note: Option<(String, Instant)> = None;
    loop {
        let start = Instant::now();
        let view = View {
            mode: state.mode,
            shininess: subject.shininess(),
            overlay: state.overlay,
            diff: state.diff,
        };
        let frame = render_frame(
            &mut subject,
            state.frame,
            view,
            TierTint::CMY,
            &mut image,
            &mut reference,
        )?;
        let elapsed = start.elapsed();
        if note
            .as_ref()
            .is_some_and(|(_, until)| Instant::now() > *until)
        {
            note = None;
        }
        let light = match &note {
            Some((why, _)) => why.clone(),
            None => subject.light_line(),
        };
        compose(
            &mut screen,
            &frame.view,
            &status_lines(view, &frame, elapsed.as_secs_f64(), &light),
        );
        window.update(&screen);
        for event in window.events() {
            match event {
                SimulatorEvent::Quit => return Ok(()),
                SimulatorEvent::KeyDown { keycode, .. } => match handle_key(&mut state, keycode) {
                    Key::Quit => return Ok(()),
                    Key::Shininess(up) => subject.change_shininess(up)?,
                    Key::Light(turn) => match subject.move_light(turn) {
                        Ok(()) => note = None,
                        // Refused (out of the core's range): the light stays.
                        Err(Error::Input(why)) => {
                            note = Some((format!("not moved: {why}"), Instant::now() + NOTE_TIME));
                        }
                        Err(e) => return Err(e),
                    },
                    Key::View | Key::None => {}
                },
                _ => {}
            }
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
    /// The shininess, doubled (`true`) or halved.
    Shininess(bool),
    /// The first light moved.
    Light(Turn),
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
            Key::Shininess(true)
        }
        Keycode::Minus | Keycode::KpMinus | Keycode::LeftBracket => Key::Shininess(false),
        Keycode::Left => Key::Light(Turn::Left),
        Keycode::Right => Key::Light(Turn::Right),
        Keycode::Up => Key::Light(Turn::Up),
        Keycode::Down => Key::Light(Turn::Down),
        _ => Key::None,
    }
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
