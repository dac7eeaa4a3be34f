//! Helpers shared by the integration tests: a seeded noise generator and tone builders.

#![allow(dead_code)]

use std::f64::consts::PI;

/// Marsaglia's xorshift64 generator: deterministic, seeded, good enough for test noise.
pub struct XorShift64(u64);

impl XorShift64 {
    /// A generator started from `seed` (0 is replaced, since it is a fixed point).
    pub fn new(seed: u64) -> Self {
        Self(if seed == 0 {
            0x9E37_79B9_7F4A_7C15
        } else {
            seed
        })
    }

    /// Next raw 64-bit state.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }

    /// Uniform on [0, 1), from the top 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on [−√3, √3): zero mean, unit variance.
    pub fn unit_uniform(&mut self) -> f64 {
        (2.0 * self.uniform() - 1.0) * 3f64.sqrt()
    }

    /// `n` samples of [`Self::unit_uniform`].
    pub fn noise(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.unit_uniform()).collect()
    }
}

/// `amplitude · sin(2π f t_i + phase)` at t_i = i/fs, i = 0, …, n−1.
pub fn sine(n: usize, fs: f64, f: f64, amplitude: f64, phase: f64) -> Vec<f64> {
    (0..n)
        .map(|i| amplitude * (2.0 * PI * f * i as f64 / fs + phase).sin())
        .collect()
}

/// Population mean and variance of `x`.
pub fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var)
}
