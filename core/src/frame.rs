//! One frame, end to end: the vertex pass, then band by band: clear, walk
//! the triangles (reject, clip, cull, classify, rasterize and shade), write
//! the band out.
//!
//! The vertex pass runs once per frame into a caller buffer of
//! [`ProjectedVertex`] (10 bytes per mesh vertex). Each band then walks the
//! whole triangle list: a triangle outside the band costs a few compares; one
//! that spans several bands is set up (and classified) in each. Counters are
//! kept exact by counting each triangle in its *home band*, the band that
//! holds its first pixel row (clamped to the frame), so they are the same
//! for every band height as long as the bands cover the frame once each, as
//! [`Frame::draw`] does.

use core::convert::Infallible;
use core::fmt;

use embedded_graphics::Pixel;
use embedded_graphics::prelude::{DrawTarget, Point, Size};
use embedded_graphics::primitives::Rectangle;
use heapless::Vec;

use crate::classify::{HighlightCone, Test, TriangleNormals};
use crate::clip::clip_triangle;
use crate::math::wide::mul_u32;
use crate::math::{Normal, normalize_q15};
use crate::mesh::{Mesh, Triangle};
use crate::raster::{EXACT_WEIGHTS_AREA2, Footprint, ScreenVertex, Setup};
use crate::shade::{
    Cutoff, FrameLight, MAX_LIGHTS, PixelCounts, PixelShader, Shading, ShadingMode, SpecularPolicy,
};
use crate::stats::Stats;
use crate::target::{BandBuffer, BufferError, OutputColor};
use crate::transform::{
    Camera, Outcode, Pose, PoseError, ProjectedVertex, SUBPIXELS, Transform, Viewport,
};

/// In adaptive mode, the least doubled area (sub-pixels^2) of a triangle
/// that is classified: 2 x 8 pixels^2, measured on the firmware's scenes
/// (see `firmware/README.md`). Smaller ones use the per-pixel early-out.
pub const CLASSIFY_MIN_AREA2: i32 = 2 * 8 * 256;

/// What to render: a mesh, its shading and the camera.
#[derive(Debug)]
pub struct Scene<'a, C> {
    /// The mesh.
    pub mesh: Mesh<'a>,
    /// Material and lights, precomputed for colour format `C`.
    pub shading: &'a Shading<C>,
    /// The camera.
    pub camera: &'a Camera,
}

/// How to render a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions<C> {
    /// Which specular test to run.
    pub mode: ShadingMode,
    /// Colour of pixels no triangle covers.
    pub background: C,
    /// In [`ShadingMode::Blinn`], also run the exact classifier on every
    /// triangle and count significant specular terms in triangles it calls
    /// Lambert ([`Stats::specular_missed`]; must be zero). For tests.
    pub audit: bool,
    /// Blend the pixels of triangles whose specular term is evaluated 50/50
    /// with this colour: shows what the classifier picked.
    pub blinn_tint: Option<C>,
}

impl<C> RenderOptions<C> {
    /// Adaptive mode on `background`, no audit.
    pub const fn new(background: C) -> Self {
        Self {
            mode: ShadingMode::Adaptive,
            background,
            audit: false,
            blinn_tint: None,
        }
    }

    /// The same options with another mode.
    pub const fn with_mode(mut self, mode: ShadingMode) -> Self {
        self.mode = mode;
        self
    }
}

/// Why a frame could not be rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum RenderError<E> {
    /// A caller buffer is too small.
    Buffer(BufferError),
    /// The pose is out of range.
    Pose(PoseError),
    /// The band buffer's rows are not as wide as the viewport.
    BandWidth {
        /// Viewport width.
        viewport: u16,
        /// Band width.
        band: usize,
    },
    /// The draw target failed.
    Draw(E),
}

impl<E: fmt::Debug> fmt::Display for RenderError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Buffer(e) => write!(f, "{e}"),
            Self::Pose(e) => write!(f, "{e}"),
            Self::BandWidth { viewport, band } => write!(
                f,
                "band rows are {band} pixels wide but the viewport is {viewport}"
            ),
            Self::Draw(e) => write!(f, "draw target error: {e:?}"),
        }
    }
}

impl<E: fmt::Debug> core::error::Error for RenderError<E> {}

impl<E> From<BufferError> for RenderError<E> {
    fn from(e: BufferError) -> Self {
        Self::Buffer(e)
    }
}

impl RenderError<Infallible> {
    /// The same error for any draw-target error type.
    pub fn widen<E>(self) -> RenderError<E> {
        match self {
            Self::Buffer(e) => RenderError::Buffer(e),
            Self::Pose(e) => RenderError::Pose(e),
            Self::BandWidth { viewport, band } => RenderError::BandWidth { viewport, band },
            Self::Draw(never) => match never {},
        }
    }
}

/// A frame in progress: the vertex pass is done, bands can be rendered.
#[derive(Debug)]
pub struct Frame<'m, 'v, C> {
    mesh: Mesh<'m>,
    vertices: &'v [ProjectedVertex],
    transform: Transform,
    shader: PixelShader,
    options: RenderOptions<C>,
    viewport: Viewport,
    stats: Stats,
}

/// The rows of one band, in the forms the per-triangle tests need.
#[derive(Clone, Copy, Debug)]
struct BandRange {
    y0: i32,
    /// Rows of the band inside the frame (0 past the bottom).
    rows: i32,
    /// Sub-pixel `y` of the centres of the band's first and last rows.
    centre_lo: i32,
    centre_hi: i32,
    /// A triangle's home band is this one when its smallest `y` is in
    /// `(home_lo, home_hi]`: its first row of pixel centres, clamped to the
    /// frame, is in the band.
    home_lo: i32,
    home_hi: i32,
}

impl BandRange {
    fn new(y0: i32, rows: i32, height: i32) -> Self {
        let centre = |row: i32| SUBPIXELS * row + 8 - 8 * height;
        let (centre_lo, centre_hi) = (centre(y0), centre(y0 + rows - 1));
        Self {
            y0,
            rows,
            centre_lo,
            centre_hi,
            home_lo: if y0 == 0 {
                i32::MIN
            } else {
                centre_lo - SUBPIXELS
            },
            home_hi: if y0 + rows >= height {
                i32::MAX
            } else {
                centre_hi
            },
        }
    }

    /// The same range with `rows` rows recorded (the tests above still use
    /// at least one row).
    fn with_rows(mut self, rows: i32) -> Self {
        self.rows = rows;
        self
    }

    /// Whether a triangle whose smallest sub-pixel `y` is `y` (or the frame's
    /// top, for one outside the view) is counted in this band.
    fn is_home(&self, y: i32) -> bool {
        y > self.home_lo && y <= self.home_hi
    }
}

/// Where a triangle stands with respect to one band, from its three
/// projected vertices alone.
#[derive(Clone, Copy, Debug)]
enum Locate {
    /// Nothing to do in this band.
    Skip,
    /// Wholly beyond one viewport, near or far plane; `home`: counted here.
    Reject { home: bool },
    /// Set it up, classify it and rasterize its rows in this band.
    Visit {
        /// Counted here (for unclipped triangles; clipped ones find out from
        /// their polygon).
        home: bool,
        /// The planes it must be clipped against, if any.
        clip_bits: u16,
    },
}

/// What became of a visited triangle.
#[derive(Clone, Copy, Debug)]
struct Outcome {
    /// Some piece was front-facing with a non-zero area.
    rasterized: bool,
    clipped: bool,
    classes: Option<Classes>,
    /// For a clipped triangle: whether this band is its home band.
    home: Option<bool>,
}

/// How one triangle is shaded, per light.
#[derive(Clone, Copy, Debug)]
struct Classes {
    /// Lights whose specular term the pixels evaluate (or test).
    mask: u8,
    /// Lights the exact classifier calls Blinn, when auditing.
    audit: Option<u8>,
    /// For a triangle of the Gouraud tier: its vertex codes and their
    /// fraction bits.
    gouraud: Option<([[i32; 3]; 3], u32)>,
}

impl<'m, 'v, C: OutputColor> Frame<'m, 'v, C> {
    /// Runs the vertex pass for `pose` into `vertices` (at least one entry
    /// per mesh vertex) and rotates the lights into model space.
    pub fn new(
        scene: &Scene<'m, C>,
        pose: &Pose,
        options: RenderOptions<C>,
        vertices: &'v mut [ProjectedVertex],
    ) -> Result<Self, RenderError<Infallible>> {
        pose.validate().map_err(RenderError::Pose)?;
        let mesh = scene.mesh;
        let needed = mesh.vertex_count();
        if vertices.len() < needed {
            return Err(RenderError::Buffer(BufferError::VertexBufferTooSmall {
                needed,
                available: vertices.len(),
            }));
        }
        let transform = Transform::new(scene.camera, pose);
        for (out, &p) in vertices.iter_mut().zip(mesh.positions()) {
            *out = transform.project_vertex(p);
        }
        let vertices: &'v [ProjectedVertex] = vertices;
        let shading = scene.shading;
        let viewer = pose.viewer_in_model().unwrap_or([0, 0, 0]);
        let mut lights = Vec::<FrameLight, MAX_LIGHTS>::new();
        for terms in shading.lights() {
            let l = pose.to_model(terms.direction()).unwrap_or([0, 0, 0]);
            let sum = core::array::from_fn(|k| i64::from(l[k]) + i64::from(viewer[k]));
            // L = -V: no half vector, no highlight from this light.
            let (h, cut) = match normalize_q15(sum) {
                Some(h) => (h, terms.cutoff().cos_q30()),
                None => ([0, 0, 0], Cutoff::NEVER),
            };
            let light = FrameLight {
                l,
                h,
                diffuse: terms.diffuse,
                specular: terms.specular,
                cut,
                cone: HighlightCone::new(h, cut, terms.cutoff().margin_q30()),
            };
            // Shading holds at most MAX_LIGHTS lights.
            let _ = lights.push(light);
        }
        let stats = Stats {
            triangles: mesh.triangle_count() as u32,
            specular_significant: (options.mode == ShadingMode::Blinn).then_some(0),
            specular_missed: (options.mode == ShadingMode::Blinn && options.audit).then_some(0),
            ..Stats::default()
        };
        Ok(Self {
            mesh,
            vertices,
            transform,
            shader: PixelShader {
                ambient: shading.ambient,
                lights,
                shininess: shading.shininess(),
                max_code: C::MAX_CODE,
                gouraud: shading.gouraud,
            },
            options,
            viewport: scene.camera.viewport(),
            stats,
        })
    }

    /// The counters so far (complete once every band has been rendered).
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The vertex pass's output, one entry per mesh vertex.
    pub fn vertices(&self) -> &[ProjectedVertex] {
        &self.vertices[..self.mesh.vertex_count()]
    }

    /// The viewport.
    pub fn viewport(&self) -> Viewport {
        self.viewport
    }

    /// Renders frame rows `first_row ..` into `band` (as many rows as it
    /// holds, up to the bottom of the frame) and returns how many rows that
    /// was. The band's colours are then ready to send, row-major.
    pub fn render_band(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        first_row: u16,
    ) -> Result<usize, RenderError<Infallible>> {
        let range = self.begin_band(band, first_row)?;
        if range.rows == 0 {
            return Ok(0);
        }
        // The counters live in a local so `draw_triangle` can update them
        // while it borrows `self`.
        let mut stats = self.stats;
        for tri in self.mesh.triangles() {
            match self.locate(tri, &range) {
                Locate::Skip => {}
                Locate::Reject { home } => stats.triangles_culled += u32::from(home),
                Locate::Visit { home, clip_bits } => {
                    let outcome = self.draw_triangle(tri, clip_bits, &range, band, &mut stats);
                    if outcome.home.unwrap_or(home) {
                        count_triangle(&mut stats, self.options.mode, outcome);
                    }
                }
            }
        }
        self.stats = stats;
        Ok(range.rows as usize)
    }

    /// Sets up, classifies and rasterizes into `band` a triangle that
    /// [`Self::locate`] found in `range`, counting its pixels in `stats`.
    #[inline(always)]
    fn draw_triangle(
        &self,
        tri: &Triangle,
        clip_bits: u16,
        range: &BandRange,
        band: &mut BandBuffer<'_, C>,
        stats: &mut Stats,
    ) -> Outcome {
        self.visit(tri, clip_bits, range, &mut |setup, classes| {
            rasterize(
                &self.shader,
                &self.options,
                stats,
                setup,
                classes,
                band,
                range.y0,
                range.rows,
            )
        })
    }

    /// Checks `band` against the viewport, clears its rows from
    /// `first_row` down to the frame's bottom, and returns their range.
    fn begin_band(
        &self,
        band: &mut BandBuffer<'_, C>,
        first_row: u16,
    ) -> Result<BandRange, RenderError<Infallible>> {
        let vp = self.viewport;
        if band.width != usize::from(vp.width()) {
            return Err(RenderError::BandWidth {
                viewport: vp.width(),
                band: band.width,
            });
        }
        let height = i32::from(vp.height());
        let y0 = i32::from(first_row);
        let rows = (band.rows as i32).min(height - y0).max(0);
        band.clear(rows as usize, self.options.background);
        Ok(BandRange::new(y0, rows.max(1), height).with_rows(rows))
    }

    /// Draws the pixels each triangle covers, with no depth test, as
    /// `color(triangle index, classed Blinn)` through `target.draw_iter`:
    /// a tool for looking at the fill rule (with `MockDisplay`, which panics
    /// when a pixel is drawn twice) and at the classifier's choices. Does
    /// not touch the counters.
    pub fn draw_coverage<D: DrawTarget<Color = C>>(
        &self,
        target: &mut D,
        mut color: impl FnMut(usize, bool) -> C,
    ) -> Result<(), D::Error> {
        let vp = self.viewport;
        let height = i32::from(vp.height());
        let range = BandRange::new(0, height, height);
        let mut result = Ok(());
        for (index, tri) in self.mesh.triangles().iter().enumerate() {
            let Locate::Visit { clip_bits, .. } = self.locate(tri, &range) else {
                continue;
            };
            self.visit(tri, clip_bits, &range, &mut |setup, classes| {
                let c = color(index, classes.mask != 0);
                setup.walk(0, height - 1, |x, y, _, _| {
                    if result.is_ok() {
                        result = target.draw_iter(core::iter::once(Pixel(Point::new(x, y), c)));
                    }
                });
            });
        }
        result
    }

    /// Where a triangle stands with respect to `band`: three index loads,
    /// the outcodes and the vertical extent. This runs for every triangle in
    /// every band, so it is kept small and the rest is out of line.
    #[inline(always)]
    fn locate(&self, tri: &Triangle, band: &BandRange) -> Locate {
        let [a, b, c] = tri.map(|i| &self.vertices[usize::from(i)]);
        let and = a.outcode.0 & b.outcode.0 & c.outcode.0;
        let or = a.outcode.0 | b.outcode.0 | c.outcode.0;
        if and & Outcode::REJECT != 0 {
            return Locate::Reject { home: band.y0 == 0 };
        }
        if or & Outcode::CLIP != 0 {
            return Locate::Visit {
                home: false,
                clip_bits: or & Outcode::CLIP,
            };
        }
        let y_lo = i32::from(a.y.min(b.y).min(c.y));
        let y_hi = i32::from(a.y.max(b.y).max(c.y));
        let home = band.is_home(y_lo);
        if !home && (y_hi < band.centre_lo || y_lo > band.centre_hi) {
            return Locate::Skip;
        }
        Locate::Visit { home, clip_bits: 0 }
    }

    /// Sets up a triangle located in `band` (clipping it first if
    /// `clip_bits` says so), classifies it, and hands each front-facing
    /// piece to `piece`.
    #[inline(never)]
    fn visit(
        &self,
        tri: &Triangle,
        clip_bits: u16,
        band: &BandRange,
        piece: &mut dyn FnMut(&Setup, Classes),
    ) -> Outcome {
        let idx = tri.map(usize::from);
        let normals = idx.map(|i| self.mesh.normals()[i]);
        if clip_bits != 0 {
            return self.visit_clipped(idx, normals, clip_bits, band, piece);
        }
        let pv = idx.map(|i| &self.vertices[i]);
        let sv: [ScreenVertex; 3] = core::array::from_fn(|k| ScreenVertex {
            x: i32::from(pv[k].x),
            y: i32::from(pv[k].y),
            depth: i32::from(pv[k].depth),
            inv_w: i32::from(pv[k].inv_w),
            normal: normals[k].to_i32(),
        });
        let Some(mut setup) = Setup::new(&sv, self.viewport) else {
            return Outcome {
                rasterized: false,
                clipped: false,
                classes: None,
                home: None,
            };
        };
        let inv_w = pv.map(|v| v.inv_w);
        let classes = self.classify(normals, Some(inv_w), setup.area2());
        if classes.gouraud.is_none() {
            setup.set_normals(&sv);
        }
        piece(&setup, classes);
        Outcome {
            rasterized: true,
            clipped: false,
            classes: Some(classes),
            home: None,
        }
    }

    /// The rare path of [`Self::visit`]: a triangle crossing the near or far
    /// plane or the guard band.
    fn visit_clipped(
        &self,
        idx: [usize; 3],
        normals: [Normal; 3],
        clip_bits: u16,
        band: &BandRange,
        piece: &mut dyn FnMut(&Setup, Classes),
    ) -> Outcome {
        let positions = idx.map(|i| self.mesh.positions()[i]);
        let poly = clip_triangle(
            &self.transform,
            positions,
            normals.map(Normal::to_i32),
            clip_bits,
        );
        let home = match poly.iter().map(|v| v.y).min() {
            Some(y) if poly.len() >= 3 => band.is_home(y),
            _ => band.y0 == 0,
        };
        // Clipped: the margin's bound on the normal length may not hold.
        let classes = self.classify(normals, None, 0);
        let mut rasterized = false;
        for i in 1..poly.len().saturating_sub(1) {
            let piece_vertices = [poly[0], poly[i], poly[i + 1]];
            if let Some(mut setup) = Setup::new(&piece_vertices, self.viewport) {
                setup.set_normals(&piece_vertices);
                rasterized = true;
                piece(&setup, classes);
            }
        }
        Outcome {
            rasterized,
            clipped: true,
            classes: rasterized.then_some(classes),
            home: Some(home),
        }
    }

    /// Renders the whole frame band by band into `band` and writes each band
    /// to `target` with one `fill_contiguous` call. Returns the counters.
    pub fn draw<D: DrawTarget<Color = C>>(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        let height = self.viewport.height();
        let width = u32::from(self.viewport.width());
        let mut row = 0u16;
        while row < height {
            let rows = self.render_band(band, row).map_err(RenderError::widen)?;
            if rows == 0 {
                break;
            }
            let area = Rectangle::new(Point::new(0, i32::from(row)), Size::new(width, rows as u32));
            target
                .fill_contiguous(&area, band.colors(rows).iter().copied())
                .map_err(RenderError::Draw)?;
            row += rows as u16;
        }
        Ok(self.stats)
    }

    /// [`Self::draw`], with `bins` so that each band visits only the
    /// triangles that reach it. The triangles are taken in chunks of
    /// consecutive ones, as many chunks as `bins` holds pairs of bytes (a
    /// pair per triangle at most): a pass before the bands counts the
    /// rejected and back-facing triangles and records the first and last
    /// band each chunk's other triangles reach; a band then skips every
    /// chunk outside it with two compares. Meshes are usually stored in a
    /// spatially coherent order, so even a few hundred bytes for thousands
    /// of triangles skip most of the list. Without bins every band tests
    /// every triangle's vertices, which with many bands is most of the
    /// per-triangle cost on a small core. Same image and counters as
    /// [`Self::draw`]; falls back to it with more than 250 bands.
    pub fn draw_binned<D: DrawTarget<Color = C>>(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        bins: &mut [u8],
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        let triangles = self.mesh.triangles();
        let chunks = (bins.len() / 2).min(triangles.len());
        if chunks == 0 {
            if triangles.is_empty() {
                return self.draw(band, target);
            }
            return Err(RenderError::Buffer(BufferError::BinsTooSmall {
                needed: 2,
                available: bins.len(),
            }));
        }
        let height = u32::from(self.viewport.height());
        let rows = (band.rows as u32).clamp(1, height);
        if height.div_ceil(rows) > 250 {
            return self.draw(band, target);
        }
        let chunk = triangles.len().div_ceil(chunks);
        self.bin(&mut bins[..2 * chunks], chunk, rows);
        let width = u32::from(self.viewport.width());
        let mut row = 0u32;
        let mut index = 0u8;
        while row < height {
            let range = self
                .begin_band(band, row as u16)
                .map_err(RenderError::widen)?;
            let rows_here = range.rows as u32;
            let mut stats = self.stats;
            for (tris, span) in triangles.chunks(chunk).zip(bins.chunks_exact(2)) {
                if index < span[0] || index > span[1] {
                    continue;
                }
                for tri in tris {
                    let Locate::Visit { home, clip_bits } = self.locate(tri, &range) else {
                        continue; // rejected ones were counted by the pass
                    };
                    let outcome = self.draw_triangle(tri, clip_bits, &range, band, &mut stats);
                    // Unclipped back faces were counted by the pass too.
                    let counted = outcome.rasterized || outcome.clipped;
                    if counted && outcome.home.unwrap_or(home) {
                        count_triangle(&mut stats, self.options.mode, outcome);
                    }
                }
            }
            self.stats = stats;
            let area = Rectangle::new(Point::new(0, row as i32), Size::new(width, rows_here));
            target
                .fill_contiguous(&area, band.colors(rows_here as usize).iter().copied())
                .map_err(RenderError::Draw)?;
            row += rows_here;
            index += 1;
        }
        Ok(self.stats)
    }

    /// The pass of [`Self::draw_binned`] before the bands: counts the
    /// rejected and back-facing triangles, and stores in each pair of `bins`
    /// the first and last band (`rows` rows each) that the other triangles
    /// of its `chunk` reach: all bands for one that needs clipping, and
    /// `(255, 0)`, which no band is in, for a chunk with nothing to draw.
    fn bin(&mut self, bins: &mut [u8], chunk: usize, rows: u32) {
        let height = i32::from(self.viewport.height());
        // floor(row / rows) = (row M) >> 24 with M = 2^24 / rows + 1, exact
        // for row * rows < 2^24 (rows and row are below 2047).
        let m = (1u32 << 24) / rows + 1;
        let band_of = |row: i32| (mul_u32(row.clamp(0, height - 1) as u32, m) >> 24) as u8;
        for (tris, span) in self
            .mesh
            .triangles()
            .chunks(chunk)
            .zip(bins.chunks_exact_mut(2))
        {
            let (mut first, mut last) = (u8::MAX, 0u8);
            for tri in tris {
                let [a, b, c] = tri.map(|i| &self.vertices[usize::from(i)]);
                let and = a.outcode.0 & b.outcode.0 & c.outcode.0;
                let or = a.outcode.0 | b.outcode.0 | c.outcode.0;
                if and & Outcode::REJECT != 0 {
                    self.stats.triangles_culled += 1;
                    continue;
                }
                if or & Outcode::CLIP != 0 {
                    (first, last) = (0, u8::MAX - 1);
                    continue;
                }
                let screen = [a, b, c].map(|v| (i32::from(v.x), i32::from(v.y)));
                let Some(footprint) = Footprint::new(screen, self.viewport) else {
                    self.stats.triangles_culled += 1;
                    continue;
                };
                let (top, bottom) = (footprint.y_min, footprint.y_max);
                first = first.min(band_of(top));
                last = last.max(band_of(bottom));
            }
            span.copy_from_slice(&[first, last]);
        }
    }

    /// Which lights each pixel of a triangle with these normals evaluates,
    /// and whether it is shaded Gouraud. `inv_w`: the perspective weights of
    /// an unclipped triangle; `None` for a clipped one. A clipped triangle,
    /// or one whose depth ratio exceeds 5/4, is classed Blinn: the
    /// classifier's margin (`setup::lighting::DIRECTION_ERROR`) assumes
    /// neither. `area2`: twice its area, sub-pixels^2.
    ///
    /// In adaptive mode a triangle of fewer than [`CLASSIFY_MIN_AREA2`]
    /// sub-pixels^2 is not classified: like every triangle in cutoff mode,
    /// its pixels run the per-pixel early-out, which on a few pixels costs
    /// less than the per-triangle test and the Gouraud set-up would save.
    /// Larger ones below [`EXACT_WEIGHTS_AREA2`] can be shaded Gouraud.
    fn classify(&self, normals: [Normal; 3], inv_w: Option<[u16; 3]>, area2: i32) -> Classes {
        let lights = &self.shader.lights;
        let all = ((1u16 << lights.len()) - 1) as u8;
        let live = lights
            .iter()
            .enumerate()
            .filter(|(_, l)| l.cut != Cutoff::NEVER)
            .fold(0u8, |m, (i, _)| m | 1 << i);
        let fallback = inv_w.is_none_or(|w| {
            let (lo, hi) = (w[0].min(w[1]).min(w[2]), w[0].max(w[1]).max(w[2]));
            4 * u32::from(hi) > 5 * u32::from(lo)
        });
        let classes = |mask, audit| Classes {
            mask,
            audit,
            gouraud: None,
        };
        let run = |tri: &TriangleNormals, test: Test| -> u8 {
            if fallback {
                return live;
            }
            lights
                .iter()
                .enumerate()
                .filter(|(i, l)| live & (1 << i) != 0 && tri.needs_specular(&l.cone, test))
                .fold(0u8, |m, (i, _)| m | 1 << i)
        };
        match self.options.mode {
            ShadingMode::Blinn => classes(
                all,
                self.options
                    .audit
                    .then(|| run(&TriangleNormals::new(normals), Test::Exact)),
            ),
            ShadingMode::Lambert => classes(0, None),
            ShadingMode::Cutoff => classes(live, None),
            ShadingMode::Adaptive if inv_w.is_some() && area2 < CLASSIFY_MIN_AREA2 => {
                classes(live, None)
            }
            ShadingMode::Adaptive => {
                let tri = TriangleNormals::new(normals);
                let mask = run(&tri, Test::Exact);
                let gouraud = match inv_w {
                    Some(w) if mask == 0 && area2 < EXACT_WEIGHTS_AREA2 => {
                        self.shader.gouraud_codes(normals, tri.min_dot(), w)
                    }
                    _ => None,
                };
                Classes {
                    mask,
                    audit: None,
                    gouraud,
                }
            }
            ShadingMode::Paper => {
                classes(run(&TriangleNormals::new(normals), Test::EdgesOnly), None)
            }
        }
    }
}

/// Rasterizes one piece of a triangle into `band` and adds what it did to
/// `stats`. The two tiers get their own inner loops: Lambert pixels do no
/// specular work at all.
#[allow(clippy::too_many_arguments)]
fn rasterize<C: OutputColor>(
    shader: &PixelShader,
    options: &RenderOptions<C>,
    stats: &mut Stats,
    setup: &Setup,
    classes: Classes,
    band: &mut BandBuffer<'_, C>,
    y0: i32,
    rows: i32,
) {
    let policy = if options.mode == ShadingMode::Blinn {
        SpecularPolicy::Always
    } else {
        SpecularPolicy::EarlyOut
    };
    let mut counts = PixelCounts::default();
    let tint = options
        .blinn_tint
        .filter(|_| classes.mask != 0)
        .map(OutputColor::to_codes);
    let shaded = if let Some((codes, shift)) = classes.gouraud {
        let blend = setup.gouraud_blend(codes, shift);
        let shaded = setup.rasterize_gouraud(band, y0, rows, &blend, shift);
        stats.pixels_gouraud += shaded;
        shaded
    } else if classes.mask == 0 && classes.audit.is_none() {
        setup.rasterize(band, y0, rows, |n| C::from_codes(shader.shade_lambert(n)))
    } else {
        setup.rasterize(band, y0, rows, |n| {
            let codes = shader.shade(n, classes.mask, policy, classes.audit, &mut counts);
            C::from_codes(match tint {
                None => codes,
                Some(t) => core::array::from_fn(|ch| (codes[ch] + t[ch]) / 2),
            })
        })
    };
    let lights = shader.lights.len() as u32;
    stats.pixels_shaded += shaded;
    stats.specular_tested += shaded * classes.mask.count_ones();
    stats.specular_evaluated += counts.evaluated;
    stats.specular_skipped += shaded * lights - counts.evaluated;
    if let Some(sig) = stats.specular_significant.as_mut() {
        *sig += counts.significant;
    }
    if let Some(missed) = stats.specular_missed.as_mut() {
        *missed += counts.significant_unclassed;
    }
}

/// Counts a triangle in its home band.
fn count_triangle(stats: &mut Stats, mode: ShadingMode, outcome: Outcome) {
    if !outcome.rasterized {
        stats.triangles_culled += 1;
        return;
    }
    stats.triangles_rasterized += 1;
    stats.triangles_clipped += u32::from(outcome.clipped);
    let blinn = match mode {
        ShadingMode::Blinn | ShadingMode::Cutoff => true,
        ShadingMode::Lambert => false,
        ShadingMode::Adaptive | ShadingMode::Paper => outcome.classes.is_some_and(|c| c.mask != 0),
    };
    if blinn {
        stats.triangles_blinn += 1;
    } else {
        stats.triangles_lambert += 1;
        stats.triangles_gouraud += u32::from(outcome.classes.is_some_and(|c| c.gouraud.is_some()));
    }
}

/// Renders one frame of `scene` at `pose` to `target`, in bands of the
/// height `band` holds, with `vertices` as the vertex-pass buffer.
pub fn render<C: OutputColor, D: DrawTarget<Color = C>>(
    scene: &Scene<'_, C>,
    pose: &Pose,
    options: RenderOptions<C>,
    vertices: &mut [ProjectedVertex],
    band: &mut BandBuffer<'_, C>,
    target: &mut D,
) -> Result<Stats, RenderError<D::Error>> {
    Frame::new(scene, pose, options, vertices)
        .map_err(RenderError::widen)?
        .draw(band, target)
}
