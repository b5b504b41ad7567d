//! One triangle in one band: where it stands ([`reach`], shared with the
//! binning pass, and [`Frame::locate`]), then the set-up, the tier choice and
//! the clipping hand-off ([`Frame::visit`]), which passes each front-facing
//! piece to a drawer.
//!
//! The cull predicate is the same everywhere: a triangle is rejected when
//! its three vertices are beyond one viewport, near or far plane (the AND
//! of their outcodes), clipped when one of them is beyond the near or far
//! plane or the guard band (the OR), and otherwise culled exactly when its
//! [`Footprint`](crate::raster::Footprint) is empty: back-facing, zero area,
//! between rows or columns of pixel centres, or small and covering none.

use crate::Viewport;
use crate::clip::clip_triangle;
use crate::math::Normal;
use crate::mesh::Triangle;
use crate::raster::{Corners, Culled, RasterTriangle, ScreenVertex};
use crate::target::OutputColor;
use crate::transform::{Outcode, ProjectedVertex};

use super::Frame;
use super::bands::BandRange;
use super::memo::ClassMemo;
use super::tiers::{Classes, Tier};

/// Where a triangle stands with respect to the view, from its vertices'
/// outcodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reach {
    /// Wholly beyond one viewport, near or far plane.
    Outside,
    /// Crosses the near or far plane or the guard band: clip against these
    /// planes.
    Clip(Outcode),
    /// Within the guard band and the depth range.
    Inside,
}

/// The outcode tests of a triangle with these vertices.
#[inline(always)]
pub(super) fn reach(a: &ProjectedVertex, b: &ProjectedVertex, c: &ProjectedVertex) -> Reach {
    let and = a.outcode & b.outcode & c.outcode;
    let or = a.outcode | b.outcode | c.outcode;
    if and.intersects(Outcode::REJECT) {
        Reach::Outside
    } else if or.intersects(Outcode::CLIP) {
        Reach::Clip(or & Outcode::CLIP)
    } else {
        Reach::Inside
    }
}

/// Where a triangle stands with respect to one band, from its three
/// projected vertices alone.
#[derive(Clone, Copy, Debug)]
pub(super) enum Locate {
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
        clip_bits: Outcode,
    },
}

/// What became of a visited triangle.
#[derive(Clone, Copy, Debug)]
pub(super) struct Visited {
    /// Some piece was front-facing with a non-zero area.
    pub rasterized: bool,
    pub clipped: bool,
    /// The tier it was shaded in, if drawn.
    pub tier: Option<Tier>,
    /// For a clipped triangle: whether this band is its home band.
    pub home: Option<bool>,
    /// Culled by the set-up's scan of a small box's centres
    /// ([`Culled::Centres`]), which a binning pass without a list leaves to
    /// the walk: the walk counts it.
    pub missed_centres: bool,
}

impl Visited {
    /// An unclipped triangle that the set-up culled, for `why`.
    pub const fn culled(why: Culled) -> Self {
        Self {
            rasterized: false,
            clipped: false,
            tier: None,
            home: None,
            missed_centres: matches!(why, Culled::Centres),
        }
    }
}

impl<C: OutputColor> Frame<'_, '_, C> {
    /// Where a triangle stands with respect to `band`: three index loads,
    /// the outcodes and the vertical extent. This runs for every triangle in
    /// every band it may reach, so it is kept small: the set-up waits for
    /// [`Self::visit`], and the clipping for its out-of-line path.
    /// `outcodes`: test [`reach`]; false only in a frame that clips nothing
    /// and whose binning pass has counted what `reach` would reject (see
    /// [`Frame::unclipped`](super::Frame)).
    #[inline(always)]
    pub(super) fn locate(&self, tri: &Triangle, band: &BandRange, outcodes: bool) -> Locate {
        let [a, b, c] = tri.map(|i| &self.vertices[usize::from(i)]);
        if outcodes {
            match reach(a, b, c) {
                Reach::Outside => return Locate::Reject { home: band.y0 == 0 },
                Reach::Clip(clip_bits) => {
                    return Locate::Visit {
                        home: false,
                        clip_bits,
                    };
                }
                Reach::Inside => {}
            }
        }
        let y_lo = i32::from(a.y.min(b.y).min(c.y));
        let y_hi = i32::from(a.y.max(b.y).max(c.y));
        let home = band.is_home(y_lo);
        if !home && (y_hi < band.centre_lo || y_lo > band.centre_hi) {
            return Locate::Skip;
        }
        Locate::Visit {
            home,
            clip_bits: Outcode::NONE,
        }
    }

    /// Sets up a triangle located in `band` (clipping it first if
    /// `clip_bits` says so; an unclipped one in place in `raster`, the
    /// walk's scratch), classifies it (through its `memo` slot, if any,
    /// when unclipped), and hands each front-facing piece to `piece`.
    /// Inlined into its callers, so that `piece` is called directly rather
    /// than through the `dyn` pointer; the clipped path keeps its polygon
    /// buffers out of line ([`Self::visit_clipped`]).
    /// Measured at 5373b3c: 0.2-0.7% fewer instructions a frame on every
    /// scene and core, and 340 B less stack on the M4F demo. `listed`: the
    /// triangle is from the binning pass's drawable list, so it is known
    /// to pass the cull test (see [`RasterTriangle::set_up`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn visit(
        &self,
        tri: &Triangle,
        clip_bits: Outcode,
        band: &BandRange,
        memo: Option<ClassMemo<'_>>,
        raster: &mut RasterTriangle,
        listed: bool,
        piece: &mut dyn FnMut(&RasterTriangle, &Classes),
    ) -> Visited {
        let idx = tri.map(usize::from);
        if !clip_bits.is_none() {
            let normals = idx.map(|i| self.mesh.normals()[i]);
            return self.visit_clipped(idx, normals, clip_bits, band, raster, piece);
        }
        let corners = self.mesh_corners(idx);
        if let Err(why) = raster.set_up(&corners, self.viewport, listed) {
            return Visited::culled(why);
        }
        let inv_w = corners.projected.map(|v| v.inv_w);
        let area2 = raster.area2();
        let classes = self.classify(corners.normals, Some(inv_w), area2, memo.map(|m| (m, tri)));
        piece(raster, &classes);
        Visited {
            rasterized: true,
            clipped: false,
            tier: Some(classes.tier()),
            home: None,
            missed_centres: false,
        }
    }

    /// The corners of the unclipped mesh triangle with vertex indices `idx`,
    /// read in place by the set-up.
    #[inline(always)]
    pub(super) fn mesh_corners(&self, idx: [usize; 3]) -> MeshCorners<'_> {
        MeshCorners {
            projected: idx.map(|i| &self.vertices[i]),
            normals: idx.map(|i| &self.mesh.normals()[i]),
        }
    }

    /// The rare path of [`Self::visit`]: a triangle crossing the near or far
    /// plane or the guard band. Out of line, so that its polygon is not in
    /// the stack frame of every visit; the clipping and the drawing of the
    /// pieces are out of line again, so that their working memory is never
    /// on the stack at once (on a 16 KB part that decides the band height).
    #[inline(never)]
    fn visit_clipped(
        &self,
        idx: [usize; 3],
        normals: [Normal; 3],
        clip_bits: Outcode,
        band: &BandRange,
        raster: &mut RasterTriangle,
        piece: &mut dyn FnMut(&RasterTriangle, &Classes),
    ) -> Visited {
        let positions = idx.map(|i| self.mesh.positions()[i]);
        let poly = clip_triangle(
            &self.transform,
            positions,
            normals.map(Normal::to_i32),
            clip_bits,
        );
        self.draw_polygon(&poly, normals, band, raster, piece)
    }

    /// Draws the clipped polygon `poly` of a triangle with vertex normals
    /// `normals` as a fan of pieces, each set up in `raster` (the walk's
    /// scratch) and drawn through `piece`.
    #[inline(never)]
    fn draw_polygon(
        &self,
        poly: &[ScreenVertex],
        normals: [Normal; 3],
        band: &BandRange,
        raster: &mut RasterTriangle,
        piece: &mut dyn FnMut(&RasterTriangle, &Classes),
    ) -> Visited {
        let home = match poly.iter().map(|v| v.y).min() {
            Some(y) if poly.len() >= 3 => band.is_home(y),
            _ => band.y0 == 0,
        };
        // Clipped: the margin's bound on the normal length may not hold.
        let classes = self.classify(normals.each_ref(), None, 0, None);
        let mut rasterized = false;
        for i in 1..poly.len().saturating_sub(1) {
            if set_up_piece(raster, [poly[0], poly[i], poly[i + 1]], self.viewport) {
                rasterized = true;
                piece(raster, &classes);
            }
        }
        Visited {
            rasterized,
            clipped: true,
            tier: rasterized.then(|| classes.tier()),
            home: Some(home),
            missed_centres: false,
        }
    }
}

/// Sets up one piece of a clipped polygon in `raster`: `true` unless it is
/// culled. Out of line, so that the set-up's temporaries are off the stack
/// again while the piece is drawn.
#[inline(never)]
fn set_up_piece(
    raster: &mut RasterTriangle,
    corners: [ScreenVertex; 3],
    viewport: Viewport,
) -> bool {
    raster.set_up(&corners, viewport, false).is_ok()
}

/// An unclipped mesh triangle's corners, read in place by the set-up: its
/// projected vertices and its normals.
#[derive(Clone, Copy, Debug)]
pub(super) struct MeshCorners<'a> {
    pub projected: [&'a ProjectedVertex; 3],
    pub normals: [&'a Normal; 3],
}

impl Corners for MeshCorners<'_> {
    #[inline(always)]
    fn xy(&self, k: usize) -> (i32, i32) {
        (
            i32::from(self.projected[k].x),
            i32::from(self.projected[k].y),
        )
    }
    #[inline(always)]
    fn depth(&self, k: usize) -> i32 {
        i32::from(self.projected[k].depth)
    }
    #[inline(always)]
    fn inv_w(&self, k: usize) -> i32 {
        i32::from(self.projected[k].inv_w)
    }
    #[inline(always)]
    fn normal(&self, k: usize) -> [i32; 3] {
        self.normals[k].to_i32()
    }
}
