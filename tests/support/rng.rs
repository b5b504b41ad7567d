//! A small deterministic generator for the tests' statistics over random
//! cases (where a proptest would shrink instead of count).

/// xorshift64*, uniform in `[0, 1)` with 53 bits.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// The next value, in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A vector of length in `(0.1, 1]`, by rejection from the cube.
    pub fn vec(&mut self) -> [f64; 3] {
        loop {
            let v = [0; 3].map(|_| self.range(-1.0, 1.0));
            let len = v.iter().map(|c| c * c).sum::<f64>().sqrt();
            if len > 0.1 && len <= 1.0 {
                return v;
            }
        }
    }
}
