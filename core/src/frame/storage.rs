//! The buffers a frame is rendered with, and whole-frame rendering through
//! them: [`RenderStorage`] owns them with their capacities in its type (for
//! a `static` in `.bss`), [`RenderBuffers`] borrows them from anywhere (a
//! `Vec` on a desktop).
//!
//! Three buffers:
//!
//! - the vertex pass's output: 10 bytes per mesh vertex, at least one entry
//!   per vertex;
//! - the band: colour plus 16-bit depth per pixel; its height, chosen once,
//!   is as many whole viewport rows as it holds (`BAND_PIXELS / width`);
//! - the bins: a pair of bytes per chunk of consecutive triangles, as many
//!   chunks as they hold, and, when they hold
//!   [`Bins::memo_bytes`](super::Bins::memo_bytes) more, the classification
//!   memo, and when they hold [`Bins::list_bytes`](super::Bins::list_bytes)
//!   more besides, the drawable list (see [`Frame::bin`]); none: every
//!   band walks every triangle. 512 bytes of chunks plus the memo suit
//!   most meshes; the list (2 bytes a triangle) saves a few percent where
//!   RAM allows it.

use core::convert::Infallible;

use embedded_graphics::prelude::DrawTarget;

use crate::stats::Stats;
use crate::target::{BandBuffer, BufferError, OutputColor};
use crate::transform::{Outcode, Pose, ProjectedVertex};

use super::{Frame, RenderError, RenderOptions, Scene};

/// A vertex-pass entry of all zero bytes.
const NO_VERTEX: ProjectedVertex = ProjectedVertex {
    x: 0,
    y: 0,
    depth: 0,
    inv_w: 0,
    outcode: Outcode::NONE,
};

/// The buffers of a renderer, in the type: `VERTICES` vertex-pass entries
/// (10 bytes each), a band of `BAND_PIXELS` pixels (colour and 16-bit depth)
/// and `BIN_BYTES` bytes of bins. `const fn` [`Self::new`], so it can be a
/// `static`; with a black fill colour it is all zero bytes and lives in
/// `.bss`.
///
/// ```
/// use embedded_graphics::mock_display::MockDisplay;
/// use embedded_graphics::pixelcolor::{Rgb565, RgbColor};
/// use glisten::math::{Normal, Vec3};
/// use glisten::math::trig::Angle;
/// use glisten::setup::{Budget, Material, demo, shapes};
/// use glisten::{Mesh, RenderOptions, RenderStorage, Scene, Shading, Viewport};
///
/// const SIZE: (usize, usize) = shapes::icosphere_size(1);
/// let mut positions = [Vec3::ZERO; SIZE.0];
/// let mut normals = [Normal::PLUS_Z; SIZE.0];
/// let mut triangles = [[0; 3]; SIZE.1];
/// let mut builder = glisten::mesh::MeshBuilder::new(&mut positions, &mut normals, &mut triangles);
/// shapes::icosphere(&mut builder, 1)?;
/// let mesh: Mesh<'_> = builder.finish()?;
///
/// let viewport = Viewport::new(32, 32).unwrap();
/// let camera = demo::camera(viewport, demo::DISTANCE)?;
/// let shading = Shading::<Rgb565>::new(&Material::PLASTIC, &demo::lighting(), Budget::default())?;
/// let scene = Scene { mesh, shading: &shading, camera: &camera };
/// let pose = demo::pose(&mesh, Angle::ZERO, 0, 36, demo::DISTANCE);
///
/// // 8-row bands of 32 pixels, 64 bytes of bins.
/// let mut storage = RenderStorage::<Rgb565, { SIZE.0 }, { 32 * 8 }, 64>::new(Rgb565::BLACK);
/// let mut display = MockDisplay::new();
/// let stats = storage.render(&scene, &pose, RenderOptions::new(Rgb565::BLACK), &mut display)?;
/// assert!(stats.pixels_shaded > 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct RenderStorage<C, const VERTICES: usize, const BAND_PIXELS: usize, const BIN_BYTES: usize>
{
    pub(super) vertices: [ProjectedVertex; VERTICES],
    pub(super) color: [C; BAND_PIXELS],
    pub(super) depth: [u16; BAND_PIXELS],
    pub(super) bins: [u8; BIN_BYTES],
}

impl<C: OutputColor, const VERTICES: usize, const BAND_PIXELS: usize, const BIN_BYTES: usize>
    RenderStorage<C, VERTICES, BAND_PIXELS, BIN_BYTES>
{
    /// Empty storage, the band filled with `fill` (every band is cleared to
    /// the background before it is drawn).
    pub const fn new(fill: C) -> Self {
        Self {
            vertices: [NO_VERTEX; VERTICES],
            color: [fill; BAND_PIXELS],
            depth: [0; BAND_PIXELS],
            bins: [0; BIN_BYTES],
        }
    }

    /// The buffers, borrowed (see [`RenderBuffers::into_parts`] for
    /// rendering band by band).
    pub fn buffers(&mut self) -> RenderBuffers<'_, C> {
        RenderBuffers::new(
            &mut self.vertices,
            &mut self.color,
            &mut self.depth,
            &mut self.bins,
        )
    }

    /// Renders one frame of `scene` at `pose` to `target`: see
    /// [`RenderBuffers::render`].
    pub fn render<D: DrawTarget<Color = C>>(
        &mut self,
        scene: &Scene<'_, C>,
        pose: &Pose,
        options: RenderOptions<C>,
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        self.buffers().render(scene, pose, options, target)
    }

    /// [`Self::render`], calling `vertex_pass` between the vertex pass and
    /// the first band (for timing).
    pub fn render_with<D: DrawTarget<Color = C>>(
        &mut self,
        scene: &Scene<'_, C>,
        pose: &Pose,
        options: RenderOptions<C>,
        target: &mut D,
        vertex_pass: impl FnOnce(),
    ) -> Result<Stats, RenderError<D::Error>> {
        self.buffers()
            .render_with(scene, pose, options, target, vertex_pass)
    }
}

/// The buffers of a renderer in caller memory: the vertex pass's, a band's
/// colour and depth, and the bins (see the [module](self)).
#[derive(Debug)]
pub struct RenderBuffers<'a, C> {
    vertices: &'a mut [ProjectedVertex],
    color: &'a mut [C],
    depth: &'a mut [u16],
    bins: &'a mut [u8],
}

impl<'a, C: OutputColor> RenderBuffers<'a, C> {
    /// The buffers over these slices (checked against each scene when it is
    /// rendered).
    pub fn new(
        vertices: &'a mut [ProjectedVertex],
        color: &'a mut [C],
        depth: &'a mut [u16],
        bins: &'a mut [u8],
    ) -> Self {
        Self {
            vertices,
            color,
            depth,
            bins,
        }
    }

    /// Renders one frame of `scene` at `pose` to `target`, in bands of as
    /// many rows as the band holds, each written with one
    /// `fill_contiguous`: with bins ([`Frame::draw_binned`]) if there are
    /// any, else with every band walking every triangle ([`Frame::draw`]).
    /// Same image and counters either way.
    ///
    /// Fails, drawing nothing, when the vertex buffer has fewer entries than
    /// the mesh has vertices, the band holds less than one row of the
    /// viewport, there is only one byte of bins (for a mesh with
    /// triangles), or the pose is out of range; and when `target` fails.
    pub fn render<D: DrawTarget<Color = C>>(
        &mut self,
        scene: &Scene<'_, C>,
        pose: &Pose,
        options: RenderOptions<C>,
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        self.render_with(scene, pose, options, target, || {})
    }

    /// [`Self::render`], calling `vertex_pass` between the vertex pass and
    /// the first band (for timing).
    pub fn render_with<D: DrawTarget<Color = C>>(
        &mut self,
        scene: &Scene<'_, C>,
        pose: &Pose,
        options: RenderOptions<C>,
        target: &mut D,
        vertex_pass: impl FnOnce(),
    ) -> Result<Stats, RenderError<D::Error>> {
        let width = scene.camera.viewport().width();
        let RenderParts {
            vertices,
            mut band,
            bins,
        } = self
            .reborrow()
            .into_parts(width)
            .map_err(RenderError::Buffer)?;
        // Borrowed in place: moved out of the `Result`, the frame (about
        // 1.1 KB) was on the stack twice.
        let mut made = Frame::new(scene, pose, options, vertices);
        let frame = match &mut made {
            Ok(frame) => frame,
            Err(e) => return Err(RenderError::<Infallible>::widen(*e)),
        };
        vertex_pass();
        if bins.is_empty() {
            frame.draw(&mut band, target)
        } else {
            frame.draw_binned(&mut band, bins, target)
        }
    }

    /// The vertex buffer, the band for rows of `width` pixels, and the bins:
    /// for rendering with a [`Frame`] directly (per band, on several cores).
    pub fn into_parts(self, width: u16) -> Result<RenderParts<'a, C>, BufferError> {
        Ok(RenderParts {
            band: BandBuffer::new(self.color, self.depth, width)?,
            vertices: self.vertices,
            bins: self.bins,
        })
    }

    /// The same buffers, for a shorter borrow.
    pub(super) fn reborrow(&mut self) -> RenderBuffers<'_, C> {
        RenderBuffers::new(
            &mut *self.vertices,
            &mut *self.color,
            &mut *self.depth,
            &mut *self.bins,
        )
    }
}

/// The buffers of [`RenderBuffers::into_parts`], for a [`Frame`]: `vertices`
/// for [`Frame::new`], `band` and `bins` for [`Frame::bin`] and
/// [`Frame::render_band_binned`].
#[derive(Debug)]
pub struct RenderParts<'b, C> {
    /// The vertex pass's buffer.
    pub vertices: &'b mut [ProjectedVertex],
    /// The band.
    pub band: BandBuffer<'b, C>,
    /// The bins.
    pub bins: &'b mut [u8],
}
