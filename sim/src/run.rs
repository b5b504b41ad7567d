//! Rendering a turntable: each frame in the chosen mode (in bands, if asked),
//! optionally again in blinn mode for `--compare`, with the counters summed
//! over the frames in `u64`.
//!
//! A mesh with several materials (an OBJ file's [`MaterialRange`]s) renders
//! through `render_objects`, one object per range, each with its own
//! material's `Shading` and all at the pose of the whole mesh, so that the
//! counters are the sums over the ranges; a mesh of one material renders
//! with `render` as before.

use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::{OriginDimensions, Point, Size};
use embedded_graphics_simulator::SimulatorDisplay;
use glisten::setup::{Budget, Material};
use glisten::{
    Mesh, Object, OutputColor, Pose, ProjectedVertex, RenderBuffers, RenderOptions, Scene, Shading,
    ShadingMode, Stats, TierTint,
};

use crate::Error;
use crate::meshes::{MaterialRange, check_materials};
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

/// One material range of a [`Renderer`]'s mesh: its triangles over all the
/// mesh's vertices, its material (`None`: the stage's) and its shading.
#[derive(Debug)]
struct Part<'m, C> {
    mesh: Mesh<'m>,
    material: Option<Material>,
    shading: Shading<C>,
}

/// The buffers a simulator renderer keeps from frame to frame, on the heap:
/// vertex state, a pair of bytes of bins per triangle (bins of one triangle
/// each) with the classification memo and the drawable list, and a band's
/// colours and depths.
#[derive(Debug)]
pub(crate) struct Buffers<C> {
    vertices: Vec<ProjectedVertex>,
    bins: Vec<u8>,
    colors: Vec<C>,
    depths: Vec<u16>,
}

impl<C: OutputColor> Buffers<C> {
    /// For `vertices` vertices' state and `triangles` triangles, in bands
    /// of `band` rows of `viewport` (`None`: the whole frame), the band
    /// cleared to `background`.
    pub(crate) fn new(
        vertices: usize,
        triangles: usize,
        viewport: glisten::Viewport,
        band: Option<u16>,
        background: C,
    ) -> Self {
        let (w, h) = (viewport.width(), viewport.height());
        let rows = band.unwrap_or(h).clamp(1, h);
        let pixels = usize::from(w) * usize::from(rows);
        Self {
            vertices: vec![ProjectedVertex::default(); vertices],
            bins: vec![
                0;
                2 * triangles
                    + glisten::Bins::memo_bytes(triangles)
                    + glisten::Bins::list_bytes(triangles)
            ],
            colors: vec![background; pixels],
            depths: vec![0; pixels],
        }
    }

    /// The core's view of them, for one frame.
    pub(crate) fn render_buffers(&mut self) -> RenderBuffers<'_, C> {
        RenderBuffers::new(
            &mut self.vertices,
            &mut self.colors,
            &mut self.depths,
            &mut self.bins,
        )
    }
}

/// A renderer for one mesh and stage in colour format `C`, with its
/// buffers, reused frame after frame.
#[derive(Debug)]
pub struct Renderer<'m, C: OutputColor> {
    /// One part per material range; one part for a mesh without materials.
    parts: Vec<Part<'m, C>>,
    camera: glisten::Camera,
    buffers: Buffers<C>,
}

impl<'m, C: OutputColor + RgbColor> Renderer<'m, C> {
    /// A renderer for `mesh` in `stage`'s material, in bands of `band` rows
    /// (`None`: the whole frame).
    pub fn new(mesh: Mesh<'m>, stage: &Stage, band: Option<u16>) -> Result<Self, Error> {
        Self::with_materials(mesh, &[], stage, band)
    }

    /// A renderer for `mesh` with its material ranges `materials` (as
    /// [`crate::meshes::load_with_warnings`] gives them, covering the
    /// triangles in order; a range without a material, and a mesh without
    /// ranges, takes `stage`'s material), in bands of `band` rows (`None`:
    /// the whole frame). At most [`crate::meshes::MAX_MATERIALS`] ranges.
    pub fn with_materials(
        mesh: Mesh<'m>,
        materials: &[MaterialRange],
        stage: &Stage,
        band: Option<u16>,
    ) -> Result<Self, Error> {
        check_materials(materials).map_err(Error::input)?;
        let whole = [MaterialRange {
            name: String::new(),
            material: None,
            triangles: 0..mesh.triangle_count(),
        }];
        let ranges = if materials.is_empty() {
            &whole[..]
        } else {
            materials
        };
        let mut parts = Vec::with_capacity(ranges.len());
        for range in ranges {
            let triangles = mesh
                .triangles()
                .get(range.triangles.clone())
                .ok_or_else(|| {
                    Error::Internal(format!(
                        "material range {:?} beyond the mesh's {} triangles",
                        range.triangles,
                        mesh.triangle_count()
                    ))
                })?;
            let part = Mesh::new(mesh.positions(), mesh.normals(), triangles)
                .map_err(|e| Error::Internal(e.to_string()))?;
            parts.push(Part {
                mesh: part,
                material: range.material,
                shading: shading(range.material.as_ref(), stage)?,
            });
        }
        Ok(Self {
            // Each object's vertex pass covers all the mesh's vertices.
            buffers: Buffers::new(
                parts.len() * mesh.vertex_count(),
                mesh.triangle_count(),
                stage.viewport,
                band,
                background::<C>(),
            ),
            parts,
            camera: stage.camera()?,
        })
    }

    /// Replaces the shading of a mesh without materials (for the live
    /// window); with materials, of every range.
    pub fn set_shading(&mut self, shading: Shading<C>) {
        for part in &mut self.parts {
            part.shading = shading.clone();
        }
    }

    /// Recomputes every range's shading for `stage` (its lights, and its
    /// material for the ranges without one of their own), for the live
    /// window.
    pub fn reshade(&mut self, stage: &Stage) -> Result<(), Error> {
        for part in &mut self.parts {
            part.shading = shading(part.material.as_ref(), stage)?;
        }
        Ok(())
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
        let mut options = RenderOptions::new(background::<C>()).with_mode(mode);
        options.tier_tint = tint;
        let mut buffers = self.buffers.render_buffers();
        let result = match self.parts.as_slice() {
            [part] => {
                let scene = Scene {
                    mesh: part.mesh,
                    shading: &part.shading,
                    camera: &self.camera,
                };
                buffers.render(&scene, pose, options, display)
            }
            parts => {
                let objects: Vec<Object<'_, C>> = parts
                    .iter()
                    .map(|part| Object {
                        mesh: part.mesh,
                        shading: &part.shading,
                        pose: *pose,
                    })
                    .collect();
                buffers.render_objects(&self.camera, &objects, options, display)
            }
        };
        result.map_err(|e| match e {
            glisten::RenderError::Pose(e) => Error::input(format!("pose: {e}")),
            e => Error::Internal(e.to_string()),
        })
    }
}

/// The shading of `material` (`None`: the stage's) under `stage`'s lights.
fn shading<C: OutputColor>(
    material: Option<&Material>,
    stage: &Stage,
) -> Result<Shading<C>, Error> {
    let material = material.unwrap_or(&stage.material);
    Shading::<C>::new(material, &stage.lighting, Budget::default())
        .map_err(|e| Error::input(e.to_string()))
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
    progress: impl FnMut(u32),
) -> Result<Outcome<C>, Error> {
    render_turntable_with_materials(mesh, &[], stage, settings, progress)
}

/// [`render_turntable`] of `mesh` with its material ranges `materials` (see
/// [`Renderer::with_materials`]).
pub fn render_turntable_with_materials<C: OutputColor + RgbColor>(
    mesh: Mesh<'_>,
    materials: &[MaterialRange],
    stage: &Stage,
    settings: RenderSettings,
    progress: impl FnMut(u32),
) -> Result<Outcome<C>, Error> {
    let mut renderer = Renderer::<C>::with_materials(mesh, materials, stage, settings.band)?;
    render_frames(
        new_display::<C>(stage),
        stage.frames,
        settings,
        |frame, mode, display| renderer.render(&stage.pose(&mesh, frame), mode, None, display),
        progress,
    )
}

/// Renders `frames` frames with `render` (given the frame, the mode and the
/// display to draw into) as `settings` say, into copies of `blank`: the
/// counters summed, and with `--compare` each frame again in blinn mode and
/// the differences; `progress` is called after each frame with the number
/// of frames done. The loop of [`render_turntable`] and of scenes.
pub fn render_frames<C: OutputColor + RgbColor>(
    blank: SimulatorDisplay<C>,
    frames: u32,
    settings: RenderSettings,
    mut render: impl FnMut(u32, ShadingMode, &mut SimulatorDisplay<C>) -> Result<Stats, Error>,
    mut progress: impl FnMut(u32),
) -> Result<Outcome<C>, Error> {
    let mut reference = settings.compare.then(|| blank.clone());
    let mut image = blank;
    let mut totals = Totals::default();
    let mut comparison = settings.compare.then(Comparison::default);
    for frame in 0..frames {
        let stats = render(frame, settings.mode, &mut image)?;
        totals.add(&stats);
        if let (Some(reference), Some(comparison)) = (reference.as_mut(), comparison.as_mut()) {
            let blinn = render(frame, ShadingMode::Blinn, reference)?;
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
