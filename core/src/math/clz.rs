//! Counting leading zeros. ARMv6-M has no `CLZ` instruction, and the
//! compiler's library routine costs about 33 instructions a call, made per
//! vertex (the reciprocal of `w`) and several times per triangle. There two
//! halving steps and a 256-byte table give the count in about a dozen
//! inline instructions; everywhere else it is the instruction. Both give
//! the same count for every input (the test below checks every bit length
//! and a million random words).

/// `v.leading_zeros()`: 32 for 0.
#[inline(always)]
pub fn leading_zeros(v: u32) -> u32 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        leading_zeros_by_table(v)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        v.leading_zeros()
    }
}

/// Leading zeros of each byte value (8 for 0).
#[cfg(any(test, all(target_arch = "arm", not(target_has_atomic = "32"))))]
const BYTE_ZEROS: [u8; 256] = {
    let mut t = [8u8; 256];
    let mut i = 1;
    while i < 256 {
        t[i] = (i as u8).leading_zeros() as u8;
        i += 1;
    }
    t
};

/// [`leading_zeros`] without the instruction: shift the top set bit into the
/// top byte in two halving steps (16 then 8 bits), then look the byte up.
/// For 0 both steps shift and the table gives 8: 16 + 8 + 8 = 32.
#[inline(always)]
#[cfg(any(test, all(target_arch = "arm", not(target_has_atomic = "32"))))]
fn leading_zeros_by_table(v: u32) -> u32 {
    let (mut n, mut x) = (0, v);
    if x >> 16 == 0 {
        n += 16;
        x <<= 16;
    }
    if x >> 24 == 0 {
        n += 8;
        x <<= 8;
    }
    n + u32::from(BYTE_ZEROS[(x >> 24) as usize])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_counts_as_the_instruction_does() {
        for bits in 0..32 {
            for v in [1u32 << bits, (1u32 << bits) | 1, u32::MAX >> (31 - bits)] {
                assert_eq!(leading_zeros_by_table(v), v.leading_zeros(), "{v:#x}");
            }
        }
        assert_eq!(leading_zeros_by_table(0), 32);
        let mut next = crate::math::xorshift64(0x2545_F491_4F6C_DD1D);
        for _ in 0..1_000_000 {
            let x = next();
            let v = (x as u32) >> (x >> 59);
            assert_eq!(leading_zeros_by_table(v), v.leading_zeros(), "{v:#x}");
        }
    }
}
