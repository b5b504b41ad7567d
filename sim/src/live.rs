//! What the live window shows, apart from SDL (so it is tested without a
//! display): the frame in the chosen view, the status lines that name every
//! counter, and the key legend, which `--help` repeats.

use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, Point};
use embedded_graphics_simulator::SimulatorDisplay;
use glisten::{OutputColor, Pose, ShadingMode, Stats, TierTint};

use crate::Error;
use crate::run::{Renderer, compare, diff_image};

/// The window's keys and what they do: the on-screen legend, the `--help`
/// text of `--window` and the `window` module's handler follow this table.
pub const KEYS: [(&str, &str); 7] = [
    (
        "1-5 or b l c a p",
        "mode: blinn, lambert, cutoff, adaptive, paper",
    ),
    ("+ - (or ] [)", "shininess times 2, divided by 2"),
    ("arrows", "move the light, 15 degrees a press"),
    (
        "o",
        "overlay: tint each tier, Phong-Blinn cyan, Phong-Lambert magenta, Gouraud yellow",
    ),
    ("d", "difference against blinn mode, amplified"),
    ("space", "pause or resume the turntable"),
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
         libsdl2-dev), with the counters and a key legend under it. Keys: {}.",
        keys.join("; ")
    )
}

/// The on-screen key legend: one line, drawn in the 4x6 font so that it
/// fits [`LEGEND_PIXELS`].
pub const LEGEND: &str = "keys: 1-5/b l c a p mode, + - ] [ shininess, arrows light, o tiers, d diff, space pause, q quit";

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
    /// The shininess shown on screen.
    pub shininess: u16,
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

/// Renders the frame at `pose` as `view` asks, with `overlay` the tier
/// tints of the overlay ([`TierTint::CMY`] in the window). The difference
/// view always compares the shaded image, without the overlay's tint, so it
/// shows what the mode changes in the picture.
pub fn render_frame<C>(
    renderer: &mut Renderer<'_, C>,
    pose: &Pose,
    view: View,
    overlay: TierTint<C>,
    image: &mut SimulatorDisplay<C>,
    reference: &mut SimulatorDisplay<C>,
) -> Result<LiveFrame, Error>
where
    C: OutputColor + RgbColor + Into<Rgb888>,
{
    let tint = (view.overlay && !view.diff).then_some(overlay);
    let stats = renderer.render(pose, view.mode, tint, image)?;
    if !view.diff {
        return Ok(LiveFrame {
            view: to_rgb888(image),
            stats,
            max_diff: None,
        });
    }
    renderer.render(pose, ShadingMode::Blinn, None, reference)?;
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
/// each number named; the triangles by class; the frame time; with the
/// overlay on, its colours ([`OVERLAY`]). The [`LEGEND`] goes under them.
pub fn status_lines(view: View, frame: &LiveFrame, seconds: f64) -> [String; STATUS_LINES] {
    let s = &frame.stats;
    let pairs = s.specular_evaluated + s.specular_skipped;
    let skipped = if pairs > 0 {
        100.0 * f64::from(s.specular_skipped) / f64::from(pairs)
    } else {
        0.0
    };
    let mut first = format!("{} n={}", view.mode.name(), view.shininess);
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
        if view.overlay && !view.diff {
            OVERLAY.to_string()
        } else {
            String::new()
        },
    ]
}

/// The status lines: [`status_lines`].
pub const STATUS_LINES: usize = 5;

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
        let mut renderer = Renderer::<Rgb565>::new(mesh, &scene, None).unwrap();
        let (mut image, mut reference) = (new_display(&scene), new_display(&scene));
        let pose = scene.pose(&mesh, 0);
        let tint = TierTint::<Rgb565>::CMY;
        let view = View {
            mode: ShadingMode::Adaptive,
            shininess: 64,
            overlay: true,
            diff: true,
        };
        let frame =
            render_frame(&mut renderer, &pose, view, tint, &mut image, &mut reference).unwrap();
        assert!(frame.max_diff.unwrap() <= 1, "{:?}", frame.max_diff);
        // What the window did before: the tinted image against blinn.
        let mut tinted = new_display(&scene);
        renderer
            .render(&pose, ShadingMode::Adaptive, Some(tint), &mut tinted)
            .unwrap();
        assert!(compare(&tinted, &reference).0 > 1);
        // Without the difference view, the overlay is shown.
        let shown = render_frame(
            &mut renderer,
            &pose,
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
            shininess: 2048,
            overlay: true,
            diff: true,
        };
        let lines = status_lines(view, &frame, 0.00123);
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
        assert_eq!(lines[4], "", "no overlay in the difference view");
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
        let lines = status_lines(shown, &frame, 0.00123);
        assert_eq!(lines[0], "adaptive n=2048, overlay");
        assert_eq!(lines[4], OVERLAY);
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
            "arrows",
            "o tiers",
            "d diff",
            "space",
            "q",
        ] {
            assert!(legend.contains(token), "{token}");
        }
    }
}
