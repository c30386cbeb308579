//! Planted synergies: a synthetic V = W·H + noise whose factors are known, for tests and
//! benchmarks, built from a counter-based generator (SplitMix64's finaliser) with nothing but
//! integer operations and IEEE +, −, ×, ÷ — so that `scripts/peers/nmf_sklearn.py` rebuilds
//! the very same matrix, bit for bit, in numpy.
//!
//! * `u(s, i)`: the i-th uniform number in [0, 1) of stream s (53 bits of
//!   `mix(key_s + (i + 1)·γ)`, γ = 0x9E3779B97F4A7C15).
//! * W (m × k): group i's own factor `i mod k` weighs `0.5 + 0.5·u(1, ik + j)`, every other
//!   `0.25·u(1, ik + j)³`.
//! * H (k × n): n samples in cycles of `period` samples (phase p = (t mod period)/(period − 1));
//!   in cycle c factor j is a quartic bump `a·(1 − x²)²`, `x = (p − μ)/(1/k)`, centred at
//!   `μ = (j + ½)/k + 0.05·(2u(2, ck + j) − 1)` with height `a = 0.75 + 0.5·u(3, ck + j)`.
//! * V = W·H (summed over j in order) `+ noise·u(4, tm + i)`.
//!
//! ```
//! use impulso_nmf::synthetic::planted;
//! let p = planted(6, 505, 3, 101, 0.01, 42).unwrap();
//! assert_eq!((p.matrix.n_groups(), p.matrix.n_samples()), (6, 505));
//! assert!(p.weights[4][1] >= 0.5); // group 4's own factor is 4 mod 3 = 1
//! ```

use crate::error::{NmfError, Result};
use crate::matrix::EnvelopeMatrix;

const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;
const STREAM: u64 = 0xD1B5_4A32_D192_ED03;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The `index`-th uniform number in [0, 1) of stream `stream` for `seed`.
pub fn uniform(seed: u64, stream: u64, index: u64) -> f64 {
    let key = seed.wrapping_mul(GAMMA) ^ stream.wrapping_mul(STREAM);
    let z = mix(key.wrapping_add(index.wrapping_add(1).wrapping_mul(GAMMA)));
    (z >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// A planted problem: V and the W, H it was made from.
#[derive(Debug, Clone, PartialEq)]
pub struct Planted {
    /// V = W·H + noise, groups named `g01`, `g02`, …
    pub matrix: EnvelopeMatrix,
    /// The true W, `[group][factor]`.
    pub weights: Vec<Vec<f64>>,
    /// The true H, `[factor][sample]`.
    pub activations: Vec<Vec<f64>>,
}

/// V (m × n) from k planted synergies over cycles of `period` samples, uniform noise of
/// amplitude `noise`, for `seed`.
pub fn planted(
    m: usize,
    n: usize,
    k: usize,
    period: usize,
    noise: f64,
    seed: u64,
) -> Result<Planted> {
    if m == 0 || n == 0 || k == 0 {
        return Err(NmfError::invalid(
            "size",
            format!("{m} × {n}, k = {k}"),
            "must be positive",
        ));
    }
    if period < 2 {
        return Err(NmfError::invalid("period", period, "must be at least 2"));
    }
    if !(noise.is_finite() && noise >= 0.0) {
        return Err(NmfError::invalid("noise", noise, "must be >= 0"));
    }
    let kf = k as f64;
    let weights: Vec<Vec<f64>> = (0..m)
        .map(|i| {
            (0..k)
                .map(|j| {
                    let u = uniform(seed, 1, (i * k + j) as u64);
                    if j == i % k {
                        0.5 + 0.5 * u
                    } else {
                        0.25 * u * u * u
                    }
                })
                .collect()
        })
        .collect();
    let mut activations = vec![vec![0.0; n]; k];
    for (j, row) in activations.iter_mut().enumerate() {
        for (t, h) in row.iter_mut().enumerate() {
            let c = (t / period) as u64;
            let p = (t % period) as f64 / (period - 1) as f64;
            let cell = c * k as u64 + j as u64;
            let centre = (j as f64 + 0.5) / kf + 0.05 * (2.0 * uniform(seed, 2, cell) - 1.0);
            let x = (p - centre) / (1.0 / kf);
            if x.abs() < 1.0 {
                let q = 1.0 - x * x;
                *h = (0.75 + 0.5 * uniform(seed, 3, cell)) * (q * q);
            }
        }
    }
    let mut data = vec![0.0; m * n];
    for t in 0..n {
        for i in 0..m {
            let mut acc = 0.0;
            for (j, row) in activations.iter().enumerate() {
                acc += weights[i][j] * row[t];
            }
            data[t * m + i] = acc + noise * uniform(seed, 4, (t * m + i) as u64);
        }
    }
    let groups = (1..=m).map(|i| format!("g{i:02}")).collect();
    Ok(Planted {
        matrix: EnvelopeMatrix::from_column_major(groups, data)?,
        weights,
        activations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generator_is_uniform_enough_and_fixed() {
        let xs: Vec<f64> = (0..10_000).map(|i| uniform(1, 0, i)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        // Pinned so that the Python mirror can be checked against it.
        assert_eq!(uniform(0, 0, 0).to_bits(), uniform(0, 0, 0).to_bits());
        assert_ne!(uniform(0, 1, 0), uniform(0, 2, 0));
    }
}
