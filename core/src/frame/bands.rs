//! Band geometry, the home-band counting rule, and the binning pass.
//!
//! A band is `rows` consecutive frame rows from `y0`. Each triangle is
//! counted in exactly one band, its *home band*: the band that holds its
//! first row of pixel centres, clamped to the frame (a triangle wholly
//! outside the view, or one whose clipped polygon is empty, is at home in
//! the band at the top). So the counters are the same for every band
//! height, as long as the bands cover the frame once each.
//!
//! The binning pass runs once per frame, before the bands: it takes the
//! triangles in chunks of consecutive ones and records in a pair of bytes
//! per chunk the first and last band the chunk's triangles reach, so a band
//! skips every chunk outside it with two compares. Band indices are bytes:
//! a frame of more than [`MAX_BINNED_BANDS`] bands is drawn unbinned.

use crate::mesh::Triangle;
use crate::raster::Footprint;
use crate::stats::Stats;
use crate::transform::{ProjectedVertex, SUBPIXELS, Viewport};

use super::memo::ClassMemo;
use super::triangle::{Reach, reach};

/// The most bands a binned frame has (band indices are bytes, and 255 marks
/// a chunk with nothing to draw).
pub const MAX_BINNED_BANDS: u32 = 250;

/// The rows of one band, in the forms the per-triangle tests need.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct BandRange {
    pub y0: i32,
    /// Rows of the band inside the frame (0 past the bottom).
    pub rows: i32,
    /// Sub-pixel `y` of the centres of the band's first and last rows.
    pub centre_lo: i32,
    pub centre_hi: i32,
    /// A triangle's home band is this one when its smallest `y` is in
    /// `(home_lo, home_hi]`: its first row of pixel centres, clamped to the
    /// frame, is in the band.
    home_lo: i32,
    home_hi: i32,
}

impl BandRange {
    /// Rows `y0 .. y0 + rows` (at least one) of a frame `height` rows high.
    /// Row `j` has its centre at sub-pixel `y = 16 j + 8 - 8 height`.
    pub fn new(y0: i32, rows: i32, height: i32) -> Self {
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
    pub fn with_rows(mut self, rows: i32) -> Self {
        self.rows = rows;
        self
    }

    /// Whether a triangle whose smallest sub-pixel `y` is `y` (or the frame's
    /// top, for one outside the view) is counted in this band.
    pub fn is_home(&self, y: i32) -> bool {
        y > self.home_lo && y <= self.home_hi
    }
}

/// The band that holds a frame row, for bands of `rows` rows:
/// `floor(row / rows) = (row M) >> 24` with `M = 2^24 / rows + 1`, exact for
/// `row * rows < 2^24` (rows and row are below 2047), rows clamped to the
/// frame. For a frame of at most [`MAX_BINNED_BANDS`] bands (the binning
/// pass's, the only user) `row < 250 rows`, so `row M < 250 (2^24 + rows)
/// < 2^32`: a 32-bit multiply (the widening one is about 16 instructions
/// on ARMv6-M).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct BandIndex {
    m: u32,
    height: i32,
}

impl BandIndex {
    /// Bands of `rows` rows (at least 1) in a frame `height` rows high,
    /// at most [`MAX_BINNED_BANDS`] of them.
    pub fn new(rows: u32, height: i32) -> Self {
        debug_assert!((height.max(0) as u32).div_ceil(rows) <= MAX_BINNED_BANDS);
        Self {
            m: (1u32 << 24) / rows + 1,
            height,
        }
    }

    /// The band of frame row `row`, clamped to the frame.
    #[inline(always)]
    pub fn of(&self, row: i32) -> u8 {
        ((row.clamp(0, self.height - 1) as u32).wrapping_mul(self.m) >> 24) as u8
    }
}

/// The outcome of [`super::Frame::bin`]: which bands each chunk of
/// consecutive triangles reaches, for [`super::Frame::render_band_binned`].
///
/// Without a binning pass (no bins, or more than [`MAX_BINNED_BANDS`]
/// bands) every triangle is in one chunk that every band walks, and each
/// band counts its own rejected and back-facing triangles.
#[derive(Clone, Copy, Debug)]
pub struct Bins<'b> {
    /// `(first, last)` band of each chunk.
    pub(super) spans: &'b [u8],
    /// The drawable list, if the bins hold one: the indices (little-endian
    /// `u16` pairs, in mesh order) of the triangles the pass found
    /// drawable, whose chunks the spans are of. Without it the chunks are
    /// of the mesh's own list.
    pub(super) list: Option<&'b [u8]>,
    /// The classification memo, if the bins hold one.
    pub(super) memo: Option<ClassMemo<'b>>,
    /// Triangles per chunk (at least 1).
    pub(super) chunk: usize,
    /// The band height the spans are in, if the pass ran.
    pub(super) index: Option<BandIndex>,
}

/// The span of the single chunk of an unbinned frame: every band.
const EVERY_BAND: [u8; 2] = [0, u8::MAX];

impl Bins<'static> {
    /// One chunk of `triangles` triangles that every band walks, with no
    /// pass before the bands.
    pub(super) fn unbinned(triangles: usize) -> Self {
        Self {
            spans: &EVERY_BAND,
            list: None,
            memo: None,
            chunk: triangles.max(1),
            index: None,
        }
    }
}

impl Bins<'_> {
    /// The bytes of the classification memo of a mesh of `triangles`
    /// triangles, `ceil(triangles / 4)`: bins of this many bytes more than
    /// the chunks' pairs keep each triangle's adaptive tier from band to
    /// band (see [`super::Frame::bin`]).
    pub const fn memo_bytes(triangles: usize) -> usize {
        ClassMemo::bytes(triangles)
    }

    /// The bytes of the drawable list of a mesh of `triangles` triangles,
    /// 2 a triangle (none above 65,536 triangles, whose indices a list
    /// cannot hold): bins of this many bytes more than the memo and the
    /// chunks' pairs let each band walk only the triangles the binning
    /// pass found drawable (see [`super::Frame::bin`]).
    pub const fn list_bytes(triangles: usize) -> usize {
        if triangles <= 1 << 16 {
            2 * triangles
        } else {
            0
        }
    }

    /// Whether the binning pass ran (and counted the rejected and
    /// back-facing unclipped triangles).
    pub fn is_binned(&self) -> bool {
        self.index.is_some()
    }

    /// Whether the bins hold a drawable list, so that the bands walk only
    /// the triangles the binning pass found drawable.
    pub fn is_listed(&self) -> bool {
        self.list.is_some()
    }

    /// The first and last band index of frame rows `y0 .. y0 + rows` (at
    /// least one; 0 and 0 unbinned: the single chunk spans every band).
    pub(super) fn bands_of(&self, y0: i32, rows: usize) -> (u8, u8) {
        match self.index {
            Some(index) => {
                let last = y0.saturating_add(rows.clamp(1, 1 << 16) as i32 - 1);
                (index.of(y0), index.of(last))
            }
            None => (0, 0),
        }
    }
}

/// The first and last band (from `index`) a triangle reaches, for the
/// binning pass: `None` (counted in `stats`) for one rejected or culled,
/// and every band for one that needs clipping. The cull test is [`reach`]
/// and [`Footprint`], as in the band walk, so the two agree on what is
/// drawn; `SCAN`: with [`Footprint::new`]'s scan of a small box's centres
/// (for the drawable list, which then holds no triangle that draws
/// nothing), else [`Footprint::bounds`] only, and the band walk's set-up
/// scans and counts the rest: without a list the walk visits them anyway,
/// and scanning in both places cost the demo scene 0.8% (M4F).
///
/// `OUTCODES`: test [`reach`] first. A frame with no vertex beyond the near
/// or far plane or the guard band can skip it: no triangle needs clipping,
/// and one that `reach` rejects (wholly beyond a viewport side) has an
/// empty footprint, culled and counted the same.
#[inline(always)]
fn bands_reached<const SCAN: bool, const OUTCODES: bool>(
    tri: &Triangle,
    vertices: &[ProjectedVertex],
    viewport: Viewport,
    stats: &mut Stats,
    index: BandIndex,
) -> Option<(u8, u8)> {
    let [a, b, c] = tri.map(|i| &vertices[usize::from(i)]);
    if OUTCODES {
        match reach(a, b, c) {
            Reach::Outside => {
                stats.triangles_culled += 1;
                return None;
            }
            Reach::Clip(_) => return Some((0, u8::MAX - 1)),
            Reach::Inside => {}
        }
    }
    let screen = [a, b, c].map(|v| (i32::from(v.x), i32::from(v.y)));
    let footprint = if SCAN {
        Footprint::new(screen, viewport)
    } else {
        Footprint::bounds(screen, viewport)
    };
    let Some(footprint) = footprint else {
        stats.triangles_culled += 1;
        return None;
    };
    Some((index.of(footprint.y_min), index.of(footprint.y_max)))
}

/// The binning pass over the mesh's list: counts the rejected and
/// back-facing triangles in `stats`, and stores in each pair of `spans` the
/// first and last band that the other triangles of its `chunk` reach (see
/// [`bands_reached`]), and `(255, 0)`, which no band is in, for a chunk
/// with nothing to draw. `OUTCODES` as in [`bands_reached`].
#[inline(always)]
pub(super) fn bin<const OUTCODES: bool>(
    triangles: &[Triangle],
    vertices: &[ProjectedVertex],
    viewport: Viewport,
    stats: &mut Stats,
    spans: &mut [u8],
    chunk: usize,
    index: BandIndex,
) {
    for (tris, span) in triangles.chunks(chunk).zip(spans.chunks_exact_mut(2)) {
        let (mut first, mut last) = (u8::MAX, 0u8);
        for tri in tris {
            if let Some((lo, hi)) =
                bands_reached::<false, OUTCODES>(tri, vertices, viewport, stats, index)
            {
                (first, last) = (first.min(lo), last.max(hi));
            }
        }
        span.copy_from_slice(&[first, last]);
    }
}

/// The binning pass with a drawable list: as [`bin`], but it writes the
/// index of each triangle it does not cull into `list` (2 bytes each, at
/// least 2 a triangle of `triangles`, which are at most 65,536), and the
/// spans are of chunks of `chunk` consecutive entries of that list.
/// Returns the entries written and the spans filled.
#[inline(always)]
pub(super) fn bin_listed<const OUTCODES: bool>(
    triangles: &[Triangle],
    vertices: &[ProjectedVertex],
    viewport: Viewport,
    stats: &mut Stats,
    (spans, list): (&mut [u8], &mut [u8]),
    chunk: usize,
    index: BandIndex,
) -> (usize, usize) {
    let (mut listed, mut filled) = (0, 0);
    let (mut first, mut last) = (u8::MAX, 0u8);
    // Entries still to go in the current chunk: a count down, not a
    // division.
    let mut left = chunk;
    let mut close = |first: u8, last: u8, filled: &mut usize| {
        if let Some(span) = spans.get_mut(2 * *filled..2 * *filled + 2) {
            span.copy_from_slice(&[first, last]);
        }
        *filled += 1;
    };
    for (i, tri) in triangles.iter().enumerate() {
        let Some((lo, hi)) = bands_reached::<true, OUTCODES>(tri, vertices, viewport, stats, index)
        else {
            continue;
        };
        if let Some(entry) = list.get_mut(2 * listed..2 * listed + 2) {
            entry.copy_from_slice(&(i as u16).to_le_bytes());
        }
        listed += 1;
        (first, last) = (first.min(lo), last.max(hi));
        left -= 1;
        if left == 0 {
            close(first, last, &mut filled);
            (first, last, left) = (u8::MAX, 0, chunk);
        }
    }
    if left < chunk {
        close(first, last, &mut filled);
    }
    (listed, filled)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sub-pixel `y` of the centre of row `j` in a frame `h` rows high.
    fn centre(j: i32, h: i32) -> i32 {
        16 * j + 8 - 8 * h
    }

    #[test]
    fn band_centres() {
        let r = BandRange::new(8, 4, 32);
        assert_eq!((r.centre_lo, r.centre_hi), (centre(8, 32), centre(11, 32)));
        assert_eq!(BandRange::new(8, 1, 32).with_rows(0).rows, 0);
    }

    #[test]
    fn every_row_has_one_home_band() {
        // For every sub-pixel y from far above the frame to far below, and
        // several band heights, exactly one band is home.
        let h = 30;
        for rows in [1, 4, 7, 16, 30] {
            let bands: heapless::Vec<BandRange, 32> = (0..h)
                .step_by(rows as usize)
                .map(|y0| BandRange::new(y0, rows.min(h - y0), h))
                .collect();
            for y in -16 * h..16 * h {
                let homes = bands.iter().filter(|b| b.is_home(y)).count();
                assert_eq!(homes, 1, "rows {rows}, y {y}");
            }
            assert_eq!(bands.iter().filter(|b| b.is_home(i32::MIN + 1)).count(), 1);
            assert_eq!(bands.iter().filter(|b| b.is_home(i32::MAX)).count(), 1);
        }
    }

    #[test]
    fn home_band_holds_the_first_row_of_centres() {
        // A triangle whose smallest y is just below the centre of row j has
        // its first row of centres at j + 1; one exactly on the centre, at j.
        let (h, rows) = (32, 8);
        let home = |y: i32| {
            (0..h)
                .step_by(rows as usize)
                .find(|&y0| BandRange::new(y0, rows, h).is_home(y))
                .unwrap()
        };
        assert_eq!(home(centre(7, h)), 0);
        assert_eq!(home(centre(7, h) + 1), 8);
        assert_eq!(home(centre(8, h)), 8);
        assert_eq!(home(centre(15, h)), 8);
        assert_eq!(home(centre(15, h) + 1), 16);
        // Clamped: above the frame counts at the top, below at the bottom.
        assert_eq!(home(-10_000), 0);
        assert_eq!(home(10_000), 24);
    }

    #[test]
    fn band_index_is_floor_division() {
        for height in [1, 7, 240, 250, 251, 320, 2046] {
            for rows in [1u32, 3, 8, 9, 12, 16, 240, 2046] {
                if (height as u32).div_ceil(rows) > MAX_BINNED_BANDS {
                    continue;
                }
                let index = BandIndex::new(rows, height);
                for row in -3..height + 3 {
                    let expect = row.clamp(0, height - 1) as u32 / rows;
                    assert_eq!(u32::from(index.of(row)), expect, "{row} / {rows}");
                }
            }
        }
    }

    #[test]
    fn unbinned_is_one_chunk_for_every_band() {
        let bins = Bins::unbinned(0);
        assert_eq!((bins.chunk, bins.spans), (1, &EVERY_BAND[..]));
        assert!(!bins.is_binned());
        assert_eq!(bins.bands_of(200, 8), (0, 0));
    }
}
