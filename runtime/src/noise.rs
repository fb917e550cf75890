//! Seeded Gaussian noise that is the same on every platform.
//!
//! The uniform stream is ChaCha8 (`rand_chacha`), whose output is specified
//! bit for bit; uniforms become normals by the Box–Muller transform computed
//! with `libm` (not the platform's math library), so a seed gives the same
//! numbers — and the simulator the same byte-identical logs — everywhere.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// A stream of standard normal numbers.
#[derive(Debug, Clone)]
pub struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Gaussian {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// A uniform number in (0, 1] with 53 random bits.
    fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The next standard normal number (mean 0, variance 1).
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = libm::sqrt(-2.0 * libm::log(self.uniform()));
        let phi = 2.0 * core::f64::consts::PI * self.uniform();
        // One argument reduction for both: the same numbers as sin and cos.
        let (sin, cos) = libm::sincos(phi);
        self.spare = Some(r * sin);
        r * cos
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_and_reproducibility() {
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let (mut s1, mut s2, mut s4) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let x = g.sample();
            s1 += x;
            s2 += x * x;
            s4 += x * x * x * x;
        }
        let n = n as f64;
        assert!((s1 / n).abs() < 0.01);
        assert!((s2 / n - 1.0).abs() < 0.01);
        assert!((s4 / n - 3.0).abs() < 0.05, "kurtosis {}", s4 / n);
        let a: Vec<f64> = (0..5).map(|_| Gaussian::new(3).sample()).collect();
        assert!(a.iter().all(|&x| x == a[0]));
        let mut g1 = Gaussian::new(3);
        let mut g2 = Gaussian::new(4);
        assert_ne!(g1.sample(), g2.sample());
    }
}
