//! The classification memo: each triangle's adaptive tier, kept from the
//! first band that classifies it for the other bands it spans.
//!
//! A triangle's tier depends only on its vertex normals, its perspective
//! weights and the frame's lights, never on the band, so a triangle that
//! spans several bands gets the same answer in each. With short bands that
//! answer is the dearest part of a visit: on the micro:bit's 1-row bands a
//! classified triangle was classified again in each of its rows. The memo
//! keeps it in 2 bits per triangle, in the bins after the chunks' spans
//! ([`super::Frame::bin`]); the binning pass clears it every frame. What it
//! does not hold (a mix of Blinn and Lambert lights) is classified again.

use core::cell::Cell;

use crate::mesh::Triangle;

/// What the memo knows of a triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Memoized {
    /// Not classified yet in this frame, or a mix of Blinn and Lambert
    /// lights: classify it.
    Unknown = 0,
    /// Every light that can show a highlight is Blinn.
    Blinn = 1,
    /// Lambert for every light, and the Gouraud bound does not hold.
    Lambert = 2,
    /// Lambert for every light, and shaded Gouraud: its vertex codes (37
    /// bytes, too many to keep) are computed again in each band, but not
    /// its bound.
    Gouraud = 3,
}

/// The memo of one frame: 2 bits per triangle, triangle `i` in bits
/// `2 (i % 4) ..` of byte `i / 4`. Cells, so that the band walk, which
/// reads the frame through a shared borrow, can fill it.
#[derive(Clone, Copy, Debug)]
pub(super) struct ClassMemo<'b> {
    cells: &'b [Cell<u8>],
}

impl<'b> ClassMemo<'b> {
    /// The bytes a memo for `triangles` triangles takes.
    pub const fn bytes(triangles: usize) -> usize {
        triangles.div_ceil(4)
    }

    /// A cleared memo over `bytes` (for `4 bytes.len()` triangles).
    pub fn clear(bytes: &'b mut [u8]) -> Self {
        bytes.fill(0);
        Self {
            cells: Cell::from_mut(bytes).as_slice_of_cells(),
        }
    }

    /// The slot of `tri`, an element of `triangles` (the mesh's list).
    /// Its index comes from its address, so that the band walk carries no
    /// count of the triangles it walks (on v6-M that counter cost 0.7% of a
    /// frame, in registers it took from the loop). The byte offset is
    /// `6 index`; half of it, `3 index`, times the inverse of 3 modulo
    /// `2^bits` is `index` exactly, with no division (a library call on
    /// v6-M).
    #[inline(always)]
    pub fn slot(self, triangles: &[Triangle], tri: &Triangle) -> MemoSlot<'b> {
        const _: () = assert!(size_of::<Triangle>() == 6);
        const INVERSE_OF_3: usize = usize::MAX / 3 * 2 + 1;
        let offset = core::ptr::from_ref(tri)
            .addr()
            .wrapping_sub(triangles.as_ptr().addr());
        let index = (offset / 2).wrapping_mul(INVERSE_OF_3);
        debug_assert_eq!(index * 6, offset, "not a triangle of the list");
        MemoSlot {
            cell: self.cells.get(index / 4),
            shift: 2 * (index % 4) as u32,
        }
    }
}

/// One triangle's entry in a [`ClassMemo`] (none past its end: always
/// [`Memoized::Unknown`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct MemoSlot<'b> {
    cell: Option<&'b Cell<u8>>,
    shift: u32,
}

impl MemoSlot<'_> {
    /// What the memo holds.
    #[inline(always)]
    pub fn get(self) -> Memoized {
        match self.cell.map_or(0, |c| (c.get() >> self.shift) & 3) {
            1 => Memoized::Blinn,
            2 => Memoized::Lambert,
            3 => Memoized::Gouraud,
            _ => Memoized::Unknown,
        }
    }

    /// Records `what` (over [`Memoized::Unknown`] only: an entry is written
    /// once a frame).
    #[inline(always)]
    pub fn set(self, what: Memoized) {
        if let Some(c) = self.cell {
            c.set(c.get() | (what as u8) << self.shift);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_triangle_keeps_its_own_two_bits() {
        let mut bytes = [0xFFu8; 3];
        let memo = ClassMemo::clear(&mut bytes);
        let triangles = [[0u16; 3]; 13];
        let memo = |i: usize| memo.slot(&triangles, &triangles[i]);
        let all = [
            Memoized::Blinn,
            Memoized::Lambert,
            Memoized::Gouraud,
            Memoized::Unknown,
        ];
        for i in 0..12 {
            assert_eq!(memo(i).get(), Memoized::Unknown);
            memo(i).set(all[i % 4]);
        }
        for i in 0..12 {
            assert_eq!(memo(i).get(), all[i % 4], "triangle {i}");
        }
        // Past the end: nothing kept, nothing written.
        memo(12).set(Memoized::Gouraud);
        assert_eq!(memo(12).get(), Memoized::Unknown);
        assert_eq!(ClassMemo::bytes(12), 3);
        assert_eq!(ClassMemo::bytes(13), 4);
    }
}
