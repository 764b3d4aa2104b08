//! A seeded xorshift64 generator for the unit tests' random rays: reproducible, no dependency.

pub struct Rng(u64);

impl Rng {
    /// `seed` must not be 0 (xorshift's one fixed point).
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// Uniform in [-1, 1), from the top 53 bits.
    pub fn signed(&mut self) -> f64 {
        let s = &mut self.0;
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}
