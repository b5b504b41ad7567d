//! Several objects in one frame: each a mesh with its own pose and
//! material, all seen by one camera through one depth buffer.
//!
//! Each object gets its own [`Frame`]: its vertex pass into its own part of
//! the vertex buffer, its lights turned into its model space, its own
//! material's cut-offs (its [`Shading`], computed once per material and
//! light at set-up, so objects of one material share it) and its share of
//! the bins, in proportion to its triangles. Then band by band the band is
//! cleared once and every object's triangles are drawn into it, in the
//! order of the objects: where two objects' surfaces meet at equal depth,
//! the first one drawn keeps the pixel.
//!
//! So an object costs its own frame's work and nothing more, the counters of
//! the frame are the sums of the objects' (each counted as a frame of its
//! own would be), and a scene of one object renders exactly what
//! [`RenderBuffers::render`] renders.

use core::convert::Infallible;

use embedded_graphics::prelude::DrawTarget;

use crate::mesh::Mesh;
use crate::shade::Shading;
use crate::stats::Stats;
use crate::target::{BufferError, OutputColor};
use crate::transform::{Camera, Pose};

use super::storage::{RenderBuffers, RenderParts, RenderStorage};
use super::{Bins, Frame, RenderError, RenderOptions, Scene, band_loop};

/// The most objects one frame renders: each holds a [`Frame`] and its bins
/// on the stack while the frame is drawn, in a list with room for this
/// many whatever the count (6,088 bytes on a 64-bit desktop; a 16 KB part
/// renders one mesh with [`RenderStorage::render`] instead).
pub const MAX_OBJECTS: usize = 8;

/// One object of a scene: a mesh placed by a pose, with the shading of its
/// material under the scene's lights.
#[derive(Debug)]
pub struct Object<'a, C> {
    /// The mesh.
    pub mesh: Mesh<'a>,
    /// Its material under the scene's lights ([`Shading::new`]), for colour
    /// format `C`.
    pub shading: &'a Shading<C>,
    /// Where it is, in view space.
    pub pose: Pose,
}

impl<'a, C: OutputColor> RenderBuffers<'a, C> {
    /// Renders one frame of `objects`, seen by `camera`, to `target`: as
    /// [`Self::render`] renders one, in bands of as many rows as the band
    /// holds, each written with one `fill_contiguous`, with the bins shared
    /// out between the objects in proportion to their triangles (an object
    /// whose share is under two bytes is drawn unbinned). The vertex buffer
    /// holds every object's vertices. Returns the sums of the objects'
    /// counters.
    ///
    /// Fails, drawing nothing, with more than [`MAX_OBJECTS`] objects, when
    /// the vertex buffer has fewer entries than the objects have vertices
    /// together, the band holds less than one row of the viewport, or a
    /// pose is out of range; and when `target` fails. No objects: a frame
    /// of background.
    pub fn render_objects<D: DrawTarget<Color = C>>(
        &mut self,
        camera: &Camera,
        objects: &[Object<'_, C>],
        options: RenderOptions<C>,
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        if objects.len() > MAX_OBJECTS {
            return Err(RenderError::TooManyObjects {
                objects: objects.len(),
                max: MAX_OBJECTS,
            });
        }
        let viewport = camera.viewport();
        let RenderParts {
            vertices,
            mut band,
            bins,
        } = self
            .reborrow()
            .into_parts(viewport.width())
            .map_err(RenderError::Buffer)?;
        let needed = objects.iter().map(|o| o.mesh.vertex_count()).sum();
        if vertices.len() < needed {
            return Err(RenderError::Buffer(BufferError::VertexBufferTooSmall {
                needed,
                available: vertices.len(),
            }));
        }
        let triangles: u64 = objects.iter().map(|o| o.mesh.triangle_count() as u64).sum();
        let bin_bytes = bins.len() as u64;
        let (mut vertices, mut bins) = (vertices, bins);
        let mut frames: heapless::Vec<(Frame<'_, '_, C>, Bins<'_>), MAX_OBJECTS> =
            heapless::Vec::new();
        for object in objects {
            let (own, rest) =
                core::mem::take(&mut vertices).split_at_mut(object.mesh.vertex_count());
            vertices = rest;
            // Below the bins' length, as the triangles are below the total.
            let share = bin_bytes * object.mesh.triangle_count() as u64 / triangles.max(1);
            let (own_bins, rest) = core::mem::take(&mut bins).split_at_mut(share as usize & !1);
            bins = rest;
            let scene = Scene {
                mesh: object.mesh,
                shading: object.shading,
                camera,
            };
            let mut frame = Frame::new(&scene, &object.pose, options, own)
                .map_err(RenderError::<Infallible>::widen)?;
            let object_bins = if own_bins.is_empty() {
                Bins::unbinned(object.mesh.triangle_count())
            } else {
                frame
                    .bin(own_bins, band.rows())
                    .map_err(RenderError::<Infallible>::widen)?
            };
            // Never full: at most MAX_OBJECTS objects.
            let _ = frames.push((frame, object_bins));
        }

        band_loop(
            viewport,
            options.background,
            &mut band,
            target,
            |band, range, index| {
                for (frame, bins) in frames.iter_mut() {
                    frame.walk_rows(band, range, bins, (index, index));
                }
            },
        )?;
        let mut stats = Stats::default();
        for (frame, _) in &frames {
            stats += frame.stats();
        }
        Ok(stats)
    }
}

impl<C: OutputColor, const VERTICES: usize, const BAND_PIXELS: usize, const BIN_BYTES: usize>
    RenderStorage<C, VERTICES, BAND_PIXELS, BIN_BYTES>
{
    /// Renders one frame of `objects`: see [`RenderBuffers::render_objects`].
    pub fn render_objects<D: DrawTarget<Color = C>>(
        &mut self,
        camera: &Camera,
        objects: &[Object<'_, C>],
        options: RenderOptions<C>,
        target: &mut D,
    ) -> Result<Stats, RenderError<D::Error>> {
        self.buffers()
            .render_objects(camera, objects, options, target)
    }
}
