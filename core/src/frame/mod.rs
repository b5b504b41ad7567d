//! One frame, end to end: the vertex pass, then band by band: clear, walk
//! the triangles (reject, clip, cull, classify, rasterize and shade), write
//! the band out.
//!
//! The vertex pass runs once per frame into a caller buffer of
//! [`ProjectedVertex`] (10 bytes per mesh vertex). Each band then walks the
//! triangle list, in chunks of consecutive triangles: with bins
//! ([`Frame::bin`], which [`RenderStorage::render`] runs whenever it has
//! bin bytes), a pass before the bands records the bands each chunk
//! reaches and a band skips the chunks outside it; without ([`Frame::draw`],
//! [`Frame::render_band`], or storage with no bin bytes), the whole list is
//! one chunk that every band walks. With bins large enough for a drawable
//! list, the chunks are of the triangles the pass did not cull, so no band
//! walks a back face. A triangle of a walked chunk that is outside the band
//! costs a few compares; one that spans several bands is set up in each
//! (and classified in the first, with the memo). Counters are exact for
//! every band height (see [`bands`]).
//!
//! The parts, each in its own module:
//!
//! | module | owns |
//! |---|---|
//! | this one | [`Frame`]: the per-frame set-up (the vertex pass, and the lights in model space through `PixelShader::for_frame` in `shade`) and the single band walk |
//! | [`bands`] | band geometry, the home-band rule, the binning pass, [`Bins`] |
//! | `triangle` | the cull predicate of the pass and the walk, locate, set-up and clipping hand-off |
//! | `tiers` | each triangle's lights and tier per mode, and the per-tier piece drawer |
//! | `memo` | each triangle's tier, kept from band to band |
//! | `local` | the same three for a frame with point or spot lights or a local viewer |
//! | `counting` | the counters: per triangle and per piece |
//! | `coverage` | [`Frame::draw_coverage`] |
//! | [`objects`] | [`Object`]: several meshes, each with its pose and material, in one frame |
//! | [`storage`] | [`RenderStorage`] and [`RenderBuffers`]: the buffers and whole-frame rendering |

use core::convert::Infallible;
use core::fmt;

use embedded_graphics::prelude::{DrawTarget, Point, RgbColor, Size};
use embedded_graphics::primitives::Rectangle;

use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::raster::RasterTriangle;
use crate::shade::{PixelShader, Shading, ShadingMode};
use crate::stats::Stats;
use crate::target::{BandBuffer, BufferError, OutputColor};
use crate::transform::{Camera, Outcode, Pose, PoseError, ProjectedVertex, Transform, Viewport};

pub mod bands;
mod counting;
mod coverage;
mod local;
mod memo;
pub mod objects;
pub mod storage;
mod tiers;
mod triangle;

pub use bands::{Bins, MAX_BINNED_BANDS};
pub use objects::{MAX_OBJECTS, Object};
pub use storage::{RenderBuffers, RenderParts, RenderStorage};
pub use tiers::CLASSIFY_MIN_AREA2;

use bands::{BandIndex, BandRange};
use counting::count_triangle;
use memo::ClassMemo;
use tiers::rasterize;
use triangle::{Locate, Visited};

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
    /// The tier overlay: blend each triangle's pixels 50/50 with its tier's
    /// colour, to show what the classifier picked. `None` (the default)
    /// leaves the pixels exactly as without it.
    pub tier_tint: Option<TierTint<C>>,
}

/// The colours of the tier overlay ([`RenderOptions::tier_tint`]), one per
/// tier: each pixel of a triangle is blended 50/50 with its tier's colour
/// (the per-pixel tiers average the codes, rounding down; the Gouraud tier
/// blends its vertex codes, which it then interpolates). A triangle's tier
/// is the inner loop that shades it: in blinn and cutoff mode every
/// triangle with a light that can show a highlight is Phong-Blinn, in
/// lambert mode every one is Phong-Lambert, and only adaptive mode has
/// Gouraud triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TierTint<C> {
    /// Phong-Blinn: the pixels evaluate (or test per pixel) some light's
    /// specular term.
    pub blinn: C,
    /// Phong-Lambert: a per-pixel normal, no specular work.
    pub lambert: C,
    /// Gouraud: colour codes interpolated from the vertices
    /// ([`Stats::triangles_gouraud`]).
    pub gouraud: C,
}

impl<C> TierTint<C> {
    /// The three tiers' colours.
    pub const fn new(blinn: C, lambert: C, gouraud: C) -> Self {
        Self {
            blinn,
            lambert,
            gouraud,
        }
    }
}

impl<C: RgbColor> TierTint<C> {
    /// Cyan for Phong-Blinn, magenta for Phong-Lambert, yellow for Gouraud:
    /// the simulator window's `o` overlay.
    pub const CMY: Self = Self::new(C::CYAN, C::MAGENTA, C::YELLOW);
}

impl<C> RenderOptions<C> {
    /// Adaptive mode on `background`, no audit.
    pub const fn new(background: C) -> Self {
        Self {
            mode: ShadingMode::Adaptive,
            background,
            audit: false,
            tier_tint: None,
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
    /// More objects than a frame renders at once.
    TooManyObjects {
        /// Objects given.
        objects: usize,
        /// The most a frame renders ([`MAX_OBJECTS`]).
        max: usize,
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
            Self::TooManyObjects { objects, max } => {
                write!(f, "{objects} objects, but a frame renders at most {max}")
            }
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
            Self::TooManyObjects { objects, max } => RenderError::TooManyObjects { objects, max },
            Self::Draw(never) => match never {},
        }
    }
}

/// The vertex pass: each position projected into `out`; returns the union
/// of their outcodes. Out of line, so that its loop compiles the same
/// whatever renders the frame.
#[inline(never)]
fn vertex_pass(transform: &Transform, positions: &[Vec3], out: &mut [ProjectedVertex]) -> Outcode {
    let mut any = Outcode::NONE;
    for (out, &p) in out.iter_mut().zip(positions) {
        *out = transform.project_vertex(p);
        any |= out.outcode;
    }
    any
}

/// A frame in progress: the vertex pass is done, bands can be rendered.
#[derive(Debug)]
pub struct Frame<'m, 'v, C> {
    mesh: Mesh<'m>,
    vertices: &'v [ProjectedVertex],
    transform: Transform,
    shader: PixelShader,
    /// The shading's point and spot lights (their cones and cut-off
    /// levels), read by the local path only.
    local_terms: &'m [crate::shade::local::LocalTerms],
    options: RenderOptions<C>,
    viewport: Viewport,
    /// No vertex is beyond the near or far plane or the guard band, so no
    /// triangle needs clipping, and one wholly beyond a viewport side has
    /// an empty footprint: the binning pass and the binned band walks then
    /// skip the outcode tests, with the same outcome and the same counts.
    unclipped: bool,
    stats: Stats,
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
        let transform = Transform::for_mesh(scene.camera, pose, &mesh);
        let outcodes = vertex_pass(&transform, mesh.positions(), vertices);
        let vertices: &'v [ProjectedVertex] = vertices;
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
            shader: PixelShader::for_frame(scene.shading, pose),
            local_terms: scene.shading.local_terms(),
            options,
            viewport: scene.camera.viewport(),
            unclipped: !outcodes.intersects(Outcode::CLIP),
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
    /// was. The band's colours are then ready to send, row-major. Every
    /// triangle is tested against the band; see [`Self::render_band_binned`]
    /// for bands that skip the triangles outside them.
    pub fn render_band(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        first_row: u16,
    ) -> Result<usize, RenderError<Infallible>> {
        let bins = Bins::unbinned(self.mesh.triangle_count());
        self.walk_band(band, first_row, &bins, (0, 0))
    }

    /// [`Self::render_band`] with the bins of this frame's [`Self::bin`]:
    /// the band walks only the chunks of triangles that reach it. Any
    /// `first_row` and band height work (a band straddling two of the bins'
    /// bands walks the chunks of both), but bands of the bins' height on
    /// its band boundaries skip the most.
    ///
    /// The binning pass counted the rejected and back-facing triangles of
    /// the whole frame, so when several frames (one per core, say) each bin
    /// and render some of the bands, those two counters are each frame's
    /// whole count, the others their bands' shares.
    pub fn render_band_binned(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        first_row: u16,
        bins: &Bins<'_>,
    ) -> Result<usize, RenderError<Infallible>> {
        let bands = bins.bands_of(i32::from(first_row), band.rows());
        self.walk_band(band, first_row, bins, bands)
    }

    /// The binning pass, for bands of `band_rows` rows: takes the triangles
    /// in chunks of consecutive ones, as many chunks as `bins` holds pairs
    /// of bytes (a pair per triangle at most), counts the rejected and
    /// back-facing ones, and records the first and last band each chunk's
    /// other triangles reach; a band then skips every chunk outside it with
    /// two compares. Meshes are usually stored in a spatially coherent
    /// order, so even a few hundred bytes for thousands of triangles skip
    /// most of the list. Without bins every band tests every triangle's
    /// vertices, which with many bands is most of the per-triangle cost on a
    /// small core.
    ///
    /// When `bins` holds `ceil(triangles / 4)` bytes and a pair more, the
    /// last `ceil(triangles / 4)` of them are the frame's classification
    /// memo (2 bits per triangle, see the `memo` module): an adaptive
    /// triangle that spans several bands is then classified in the first
    /// only. The rest are the chunks' pairs. So `ceil(triangles / 4) + 512`
    /// bytes suit most meshes; with short bands the memo saves the most.
    ///
    /// When they hold [`Bins::list_bytes`] (2 per triangle) more besides,
    /// those are the drawable list: the pass writes there the index of
    /// every triangle it does not reject or cull, and the chunks are chunks
    /// of that list, so the bands never walk a back face (about half of a
    /// closed mesh's triangles). On the peer scene (two thirds back faces)
    /// that is 2.2% (M4F) and 2.6% (v6-M) of a frame, for 12.6 KB.
    ///
    /// Run it once per frame, before its bands. With more than
    /// [`MAX_BINNED_BANDS`] bands, or no triangles, it does nothing and the
    /// bins it returns walk every triangle in every band. Fails when `bins`
    /// holds fewer than 2 bytes for a mesh with triangles.
    pub fn bin<'b>(
        &mut self,
        bins: &'b mut [u8],
        band_rows: usize,
    ) -> Result<Bins<'b>, RenderError<Infallible>> {
        let triangles = self.mesh.triangles();
        let chunks = (bins.len() / 2).min(triangles.len());
        if chunks == 0 {
            if triangles.is_empty() {
                return Ok(Bins::unbinned(0));
            }
            return Err(RenderError::Buffer(BufferError::BinsTooSmall {
                needed: 2,
                available: bins.len(),
            }));
        }
        let height = u32::from(self.viewport.height());
        let rows = (band_rows.min(height as usize) as u32).max(1);
        if height.div_ceil(rows) > MAX_BINNED_BANDS {
            return Ok(Bins::unbinned(triangles.len()));
        }
        let memo_bytes = ClassMemo::bytes(triangles.len());
        let (bins, memo) = match bins.len().checked_sub(memo_bytes) {
            Some(pairs) if pairs >= 2 => {
                let (bins, memo) = bins.split_at_mut(pairs);
                (bins, Some(ClassMemo::clear(memo)))
            }
            _ => (bins, None),
        };
        let list_bytes = Bins::list_bytes(triangles.len());
        let listed = memo.is_some() && list_bytes > 0 && bins.len() >= list_bytes + 2;
        let (bins, list) = if listed {
            let (bins, list) = bins.split_at_mut(bins.len() - list_bytes);
            (bins, Some(list))
        } else {
            (bins, None)
        };
        let chunks = (bins.len() / 2).min(triangles.len());
        let chunk = triangles.len().div_ceil(chunks);
        let index = BandIndex::new(rows, height as i32);
        let spans = &mut bins[..2 * chunks];
        let (vertices, viewport, stats) = (self.vertices, self.viewport, &mut self.stats);
        let (spans, list): (&[u8], _) = match list {
            Some(list) => {
                let bins = (&mut *spans, &mut *list);
                let (entries, filled) = if self.unclipped {
                    bands::bin_listed::<false>(
                        triangles, vertices, viewport, stats, bins, chunk, index,
                    )
                } else {
                    bands::bin_listed::<true>(
                        triangles, vertices, viewport, stats, bins, chunk, index,
                    )
                };
                (&spans[..2 * filled], Some(&list[..2 * entries]))
            }
            None => {
                if self.unclipped {
                    bands::bin::<false>(triangles, vertices, viewport, stats, spans, chunk, index);
                } else {
                    bands::bin::<true>(triangles, vertices, viewport, stats, spans, chunk, index);
                }
                (spans, None)
            }
        };
        Ok(Bins {
            spans,
            list,
            memo,
            chunk,
            index: Some(index),
        })
    }

    /// Renders the whole frame band by band into `band` and writes each band
    /// to `target` with one `fill_contiguous` call. Returns the counters.
    /// Every band walks every triangle: [`Self::draw_binned`] with no bins.
    pub fn draw<D: DrawTarget<Color = C>>(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        let bins = Bins::unbinned(self.mesh.triangle_count());
        self.draw_bands(band, &bins, target)
    }

    /// [`Self::draw`], with `bins` so that each band visits only the
    /// triangles that reach it ([`Self::bin`] for bands of `band`'s
    /// height). Same image and counters as [`Self::draw`].
    pub fn draw_binned<D: DrawTarget<Color = C>>(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        bins: &mut [u8],
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        let bins = self.bin(bins, band.rows()).map_err(RenderError::widen)?;
        self.draw_bands(band, &bins, target)
    }

    /// The frame's bands from the top, each walked with `bins` and written
    /// to `target`.
    fn draw_bands<D: DrawTarget<Color = C>>(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        bins: &Bins<'_>,
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        let (viewport, background) = (self.viewport, self.options.background);
        band_loop(viewport, background, band, target, |band, range, index| {
            self.walk_rows(band, range, bins, (index, index));
        })?;
        Ok(self.stats)
    }

    /// The band walk, the one loop every way of drawing goes through: clears
    /// `band`'s rows from `first_row`, then locates, draws and counts the
    /// triangles of each chunk of `bins` that reaches the bins' bands
    /// `bands` (first and last), which hold those rows. Returns the rows
    /// rendered.
    #[inline(always)]
    fn walk_band(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        first_row: u16,
        bins: &Bins<'_>,
        bands: (u8, u8),
    ) -> Result<usize, RenderError<Infallible>> {
        let range = begin_band(self.viewport, self.options.background, band, first_row)?;
        if range.rows == 0 {
            return Ok(0);
        }
        self.walk_rows(band, &range, bins, bands);
        Ok(range.rows as usize)
    }

    /// The triangle walk of a cleared band: draws this frame's triangles of
    /// `bins` that reach `range` (the bins' bands `bands`) over what the
    /// band holds, through its depth buffer.
    #[inline(always)]
    fn walk_rows(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        range: &BandRange,
        bins: &Bins<'_>,
        bands: (u8, u8),
    ) {
        // One copy of the loop each, so the binned ones carry no test for
        // the counting they leave to the pass.
        if let Some(list) = bins.list {
            self.walk_listed(list, band, range, bins, bands);
        } else if bins.is_binned() {
            self.walk_chunks::<true>(band, range, bins, bands);
        } else {
            self.walk_chunks::<false>(band, range, bins, bands);
        }
    }

    /// The triangles of `bins`' chunks that reach `range`; `BINNED`: the
    /// binning pass ran and counted the rejected and the unclipped
    /// back-facing ones. Out of line, as [`Self::walk_listed`] is: inlined,
    /// both copies kept their locals in the renderer's stack frame (on
    /// ARMv6-M, with the frame borrowed in place, the firmware's `render`
    /// frame went from 2,752 to 1,752 B); with it, ac196d8 moved the
    /// firmware builds by -2.0% (the micro:bit, then in 1-row bands) to
    /// +0.2% (peer M4F) a frame, and the x86 host's rows by +0.01% to
    /// +0.07%.
    #[inline(never)]
    fn walk_chunks<const BINNED: bool>(
        &mut self,
        band: &mut BandBuffer<'_, C>,
        range: &BandRange,
        bins: &Bins<'_>,
        (lo, hi): (u8, u8),
    ) {
        let range = *range;
        // The counters live in a local so `draw_triangle` can update them
        // while it borrows `self`.
        let mut stats = self.stats;
        // The set-up's scratch, written in place by each triangle.
        let mut raster = RasterTriangle::EMPTY;
        let chunks = self.mesh.triangles().chunks(bins.chunk);
        for (tris, span) in chunks.zip(bins.spans.chunks_exact(2)) {
            if hi < span[0] || lo > span[1] {
                continue;
            }
            for tri in tris {
                self.walk_triangle::<BINNED, false>(
                    tri,
                    &range,
                    bins,
                    (band, &mut raster),
                    &mut stats,
                );
            }
        }
        self.stats = stats;
    }

    /// [`Self::walk_chunks`] over chunks of the bins' drawable list `list`
    /// (which only the binning pass makes): chunk `k` is its entries
    /// `k chunk ..`. Out of line: inlined beside the chunk walk, its copy of
    /// the drawing added 784 B to the M4F demo's stack, which its 32 KB do
    /// not have.
    #[inline(never)]
    fn walk_listed(
        &mut self,
        list: &[u8],
        band: &mut BandBuffer<'_, C>,
        range: &BandRange,
        bins: &Bins<'_>,
        (lo, hi): (u8, u8),
    ) {
        let range = *range;
        let mut stats = self.stats;
        let mut raster = RasterTriangle::EMPTY;
        let triangles = self.mesh.triangles();
        for (entries, span) in list.chunks(2 * bins.chunk).zip(bins.spans.chunks_exact(2)) {
            if hi < span[0] || lo > span[1] {
                continue;
            }
            for entry in entries.chunks_exact(2) {
                let i = usize::from(u16::from_le_bytes([entry[0], entry[1]]));
                if let Some(tri) = triangles.get(i) {
                    self.walk_triangle::<true, true>(
                        tri,
                        &range,
                        bins,
                        (band, &mut raster),
                        &mut stats,
                    );
                }
            }
        }
        self.stats = stats;
    }

    /// One triangle of a walked chunk: located in `range`, and drawn and
    /// counted there if it reaches it. `LISTED`: from the drawable list.
    #[inline(always)]
    fn walk_triangle<const BINNED: bool, const LISTED: bool>(
        &self,
        tri: &crate::mesh::Triangle,
        range: &BandRange,
        bins: &Bins<'_>,
        (band, raster): (&mut BandBuffer<'_, C>, &mut RasterTriangle),
        stats: &mut Stats,
    ) {
        // Where the frame clips nothing, `reach` can only reject a triangle
        // wholly beyond a viewport side, which the set-up culls as well;
        // binned, the pass counted it either way, so the walk skips the
        // test (and a listed triangle is never such a one).
        let outcodes = !(BINNED && self.unclipped);
        match self.locate(tri, range, outcodes) {
            Locate::Skip => {}
            Locate::Reject { home } => {
                stats.triangles_culled += u32::from(home && !BINNED);
            }
            Locate::Visit { home, clip_bits } => {
                let visited = self.draw_triangle::<LISTED>(
                    tri,
                    clip_bits,
                    range,
                    bins.memo,
                    (band, raster),
                    stats,
                );
                // Binned, the pass counted the culled triangles, but for
                // those only the set-up's scan culls (no list).
                let counted =
                    !BINNED || visited.rasterized || visited.clipped || visited.missed_centres;
                if counted && visited.home.unwrap_or(home) {
                    count_triangle(stats, self.options.mode, visited);
                }
            }
        }
    }

    /// Sets up, classifies (through its `memo` slot, if any) and rasterizes
    /// into `band` a triangle that [`Self::locate`] found in `range`,
    /// counting its pixels in `stats`. `LISTED`: from the drawable list.
    #[inline(always)]
    fn draw_triangle<const LISTED: bool>(
        &self,
        tri: &crate::mesh::Triangle,
        clip_bits: Outcode,
        range: &BandRange,
        memo: Option<ClassMemo<'_>>,
        (band, raster): (&mut BandBuffer<'_, C>, &mut RasterTriangle),
        stats: &mut Stats,
    ) -> Visited {
        if let Some(local) = &self.shader.local {
            return self.draw_local(tri, clip_bits, range, memo, band, stats, local);
        }
        self.visit(
            tri,
            clip_bits,
            range,
            memo,
            raster,
            LISTED,
            &mut |raster, classes| {
                rasterize(
                    &self.shader,
                    &self.options,
                    stats,
                    raster,
                    classes,
                    band,
                    range.y0,
                    range.rows,
                )
            },
        )
    }
}

/// The band loop of every whole-frame drawing (one frame's or several
/// objects'): from the top, each band is cleared to `background`, drawn by
/// `walk` (given the band, its rows and its index) and written to `target`
/// with one `fill_contiguous` call. Band `index` holds rows
/// `index * rows ..`, as in the bins (at most [`MAX_BINNED_BANDS`] bands
/// when binned; unbinned, any byte is in the single chunk's span, so the
/// index may wrap).
fn band_loop<'b, C: OutputColor, D: DrawTarget<Color = C>>(
    viewport: Viewport,
    background: C,
    band: &mut BandBuffer<'b, C>,
    target: &mut D,
    mut walk: impl FnMut(&mut BandBuffer<'b, C>, &BandRange, u8),
) -> Result<(), RenderError<D::Error>> {
    let (width, height) = (u32::from(viewport.width()), viewport.height());
    let mut row = 0u16;
    let mut index = 0u8;
    while row < height {
        let range = begin_band(viewport, background, band, row).map_err(RenderError::widen)?;
        if range.rows == 0 {
            break;
        }
        walk(band, &range, index);
        index = index.wrapping_add(1);
        let rows = range.rows as u32;
        let area = Rectangle::new(Point::new(0, i32::from(row)), Size::new(width, rows));
        target
            .fill_contiguous(&area, band.colors(rows as usize).iter().copied())
            .map_err(RenderError::Draw)?;
        row += rows as u16;
    }
    Ok(())
}

/// Checks `band` against the viewport `vp`, clears its rows from
/// `first_row` down to the frame's bottom to `background`, and returns their
/// range.
fn begin_band<C: OutputColor>(
    vp: Viewport,
    background: C,
    band: &mut BandBuffer<'_, C>,
    first_row: u16,
) -> Result<BandRange, RenderError<Infallible>> {
    if band.width != usize::from(vp.width()) {
        return Err(RenderError::BandWidth {
            viewport: vp.width(),
            band: band.width,
        });
    }
    let height = i32::from(vp.height());
    let y0 = i32::from(first_row);
    let rows = (band.rows as i32).min(height - y0).max(0);
    band.clear(rows as usize, background);
    Ok(BandRange::new(y0, rows.max(1), height).with_rows(rows))
}

#[cfg(test)]
mod tests;
