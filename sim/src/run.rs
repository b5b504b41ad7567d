//! Rendering a turntable: each frame in the chosen mode (in bands, if asked),
//! optionally again in blinn mode for `--compare`, with the counters summed
//! over the frames in `u64`.

use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::{OriginDimensions, Point, Size};
use embedded_graphics_simulator::SimulatorDisplay;
use glisten::setup::Budget;
use glisten::{
    Mesh, OutputColor, Pose, ProjectedVertex, RenderBuffers, RenderOptions, Scene, Shading,
    ShadingMode, Stats, TierTint,
};

use crate::Error;
use crate::stage::Stage;

/// The counters of [`glisten::Stats`], summed over the frames with
/// [`Stats::add`] (every counter; each saturates at `u32::MAX`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Totals {
    /// Frames rendered.
    pub frames: u64,
    /// The counters of the chosen mode, with `specular_significant` from a
    /// blinn-mode render (the chosen mode or the `--compare` reference),
    /// else `None`.
    pub stats: Stats,
}

impl Totals {
    /// Adds one frame's counters.
    pub fn add(&mut self, s: &Stats) {
        self.frames += 1;
        self.stats.add(s);
    }

    /// Adds a blinn-mode frame's significant count (nothing for `None`).
    fn add_significant(&mut self, significant: Option<u32>) {
        let mut blinn = Stats::default();
        blinn.specular_significant = significant;
        self.stats.add(&blinn);
    }
}

/// How the chosen mode differs from blinn mode, over all frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Comparison {
    /// Largest difference of one channel, in output codes (LSBs).
    pub max_diff: u32,
    /// Pixels (summed over the frames) where some channel differs.
    pub pixels_differing: u64,
}

/// What a render produced.
#[derive(Debug)]
pub struct Outcome<C: OutputColor> {
    /// The counters of the chosen mode (with `specular_significant` from
    /// blinn mode, when it was rendered).
    pub totals: Totals,
    /// With `--compare`, the difference against blinn mode.
    pub comparison: Option<Comparison>,
    /// The last frame.
    pub image: SimulatorDisplay<C>,
    /// With `--compare`, the last frame's differences, amplified
    /// ([`diff_image`]).
    pub diff: Option<SimulatorDisplay<Rgb888>>,
}

/// How to render the frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// The shading mode.
    pub mode: ShadingMode,
    /// Band height in rows; `None` for the whole frame.
    pub band: Option<u16>,
    /// Also render blinn mode and compare.
    pub compare: bool,
}

/// The background of the images.
pub fn background<C: RgbColor>() -> C {
    C::BLACK
}

/// A renderer for one mesh and stage in colour format `C`, with its
/// buffers, reused frame after frame.
#[derive(Debug)]
pub struct Renderer<'m, C: OutputColor> {
    mesh: Mesh<'m>,
    shading: Shading<C>,
    camera: glisten::Camera,
    vertices: Vec<ProjectedVertex>,
    /// A pair of bytes per triangle: bins of one triangle each.
    bins: Vec<u8>,
    colors: Vec<C>,
    depths: Vec<u16>,
}

impl<'m, C: OutputColor + RgbColor> Renderer<'m, C> {
    /// A renderer for `mesh` in `stage`, in bands of `band` rows (`None`: the
    /// whole frame).
    pub fn new(mesh: Mesh<'m>, stage: &Stage, band: Option<u16>) -> Result<Self, Error> {
        let shading = Shading::<C>::new(&stage.material, &stage.lighting, Budget::default())
            .map_err(|e| Error::input(e.to_string()))?;
        let (w, h) = (stage.viewport.width(), stage.viewport.height());
        let rows = band.unwrap_or(h).clamp(1, h);
        let pixels = usize::from(w) * usize::from(rows);
        Ok(Self {
            mesh,
            shading,
            camera: stage.camera()?,
            vertices: vec![ProjectedVertex::default(); mesh.vertex_count()],
            bins: vec![0; 2 * mesh.triangle_count()],
            colors: vec![background::<C>(); pixels],
            depths: vec![0; pixels],
        })
    }

    /// Replaces the shading (for the live window).
    pub fn set_shading(&mut self, shading: Shading<C>) {
        self.shading = shading;
    }

    /// Renders one frame at `pose` in `mode` into `display`; with `tint`,
    /// the tier overlay: each triangle's pixels are blended 50/50 with its
    /// tier's colour ([`TierTint`]).
    pub fn render(
        &mut self,
        pose: &Pose,
        mode: ShadingMode,
        tint: Option<TierTint<C>>,
        display: &mut SimulatorDisplay<C>,
    ) -> Result<Stats, Error> {
        let scene = Scene {
            mesh: self.mesh,
            shading: &self.shading,
            camera: &self.camera,
        };
        let mut options = RenderOptions::new(background::<C>()).with_mode(mode);
        options.tier_tint = tint;
        RenderBuffers::new(
            &mut self.vertices,
            &mut self.colors,
            &mut self.depths,
            &mut self.bins,
        )
        .render(&scene, pose, options, display)
        .map_err(|e| match e {
            glisten::RenderError::Pose(e) => Error::input(format!("pose: {e}")),
            e => Error::Internal(e.to_string()),
        })
    }
}

/// A display of the viewport's size, filled with the background.
pub fn new_display<C: RgbColor>(stage: &Stage) -> SimulatorDisplay<C> {
    SimulatorDisplay::with_default_color(
        Size::new(
            u32::from(stage.viewport.width()),
            u32::from(stage.viewport.height()),
        ),
        background::<C>(),
    )
}

/// Renders the turntable of `stage` with `settings`; `progress` is called
/// after each frame with the number of frames done.
pub fn render_turntable<C: OutputColor + RgbColor>(
    mesh: Mesh<'_>,
    stage: &Stage,
    settings: RenderSettings,
    mut progress: impl FnMut(u32),
) -> Result<Outcome<C>, Error> {
    let mut renderer = Renderer::<C>::new(mesh, stage, settings.band)?;
    let mut image = new_display::<C>(stage);
    let mut reference = settings.compare.then(|| new_display::<C>(stage));
    let mut totals = Totals::default();
    let mut comparison = settings.compare.then(Comparison::default);
    for frame in 0..stage.frames {
        let pose = stage.pose(&mesh, frame);
        let stats = renderer.render(&pose, settings.mode, None, &mut image)?;
        totals.add(&stats);
        if let (Some(reference), Some(comparison)) = (reference.as_mut(), comparison.as_mut()) {
            let blinn = renderer.render(&pose, ShadingMode::Blinn, None, reference)?;
            if settings.mode != ShadingMode::Blinn {
                totals.add_significant(blinn.specular_significant);
            }
            let (max, differing) = compare(&image, reference);
            comparison.max_diff = comparison.max_diff.max(max);
            comparison.pixels_differing += differing;
        }
        progress(frame + 1);
    }
    let diff = reference.as_ref().map(|r| diff_image(&image, r));
    Ok(Outcome {
        totals,
        comparison,
        image,
        diff,
    })
}

/// The channel codes of a colour.
fn codes<C: RgbColor>(c: C) -> [u8; 3] {
    [c.r(), c.g(), c.b()]
}

/// The largest channel difference (in codes) between two images of the same
/// size, and the number of pixels that differ.
pub fn compare<C: RgbColor>(a: &SimulatorDisplay<C>, b: &SimulatorDisplay<C>) -> (u32, u64) {
    let size = a.size();
    let mut max = 0;
    let mut differing = 0;
    for y in 0..size.height as i32 {
        for x in 0..size.width as i32 {
            let p = Point::new(x, y);
            let d = channel_diff(a.get_pixel(p), b.get_pixel(p));
            let m = d.into_iter().max().unwrap_or(0);
            if m > 0 {
                differing += 1;
                max = max.max(u32::from(m));
            }
        }
    }
    (max, differing)
}

fn channel_diff<C: RgbColor>(a: C, b: C) -> [u8; 3] {
    let (a, b) = (codes(a), codes(b));
    std::array::from_fn(|k| a[k].abs_diff(b[k]))
}

/// Output brightness per LSB of difference in [`diff_image`].
pub const DIFF_GAIN: u8 = 85;

/// The differences between `a` and `b`, amplified: each channel of each
/// pixel is `DIFF_GAIN` (85) times its difference in output codes, capped at
/// 255, so a 1 LSB difference shows dark, 2 LSB mid and 3 or more bright;
/// equal pixels are black.
pub fn diff_image<C: RgbColor>(
    a: &SimulatorDisplay<C>,
    b: &SimulatorDisplay<C>,
) -> SimulatorDisplay<Rgb888> {
    let size = a.size();
    let mut out = SimulatorDisplay::with_default_color(size, Rgb888::BLACK);
    for y in 0..size.height as i32 {
        for x in 0..size.width as i32 {
            let p = Point::new(x, y);
            let d =
                channel_diff(a.get_pixel(p), b.get_pixel(p)).map(|d| d.saturating_mul(DIFF_GAIN));
            if d != [0; 3] {
                let pixel = embedded_graphics::Pixel(p, Rgb888::new(d[0], d[1], d[2]));
                // Drawing into a SimulatorDisplay inside its bounds cannot fail.
                let _ = embedded_graphics::Drawable::draw(&pixel, &mut out);
            }
        }
    }
    out
}
