//! Starting points: NNDSVD and NNDSVDa (Boutsidis & Gallopoulos 2008) and seeded random.
//!
//! NNDSVD takes the leading k singular triplets (σ_j, u_j, v_j) of V. The first gives
//! `W_1 = √σ_1·|u_1|`, `H_1 = √σ_1·|v_1|`; for each other triplet, of the positive parts
//! (u⁺, v⁺) and the negative parts (u⁻, v⁻) the pair with the larger `‖u‖·‖v‖` is kept, scaled to
//! `√(σ_j·‖u‖‖v‖)·u/‖u‖` and `√(σ_j·‖u‖‖v‖)·v/‖v‖`. Values below 10⁻⁶ are set to zero; NNDSVDa
//! then fills the zeros with the mean of V (as scikit-learn's `init='nndsvda'`).
//!
//! The singular triplets come from the eigen-decomposition (faer) of the m × m Gram matrix
//! `V·Vᵀ`: `σ_j² = λ_j`, `v_j = Vᵀ·u_j / σ_j`. With m ≪ n (muscle groups × samples) this costs
//! two passes over V; the sign of each triplet does not matter to NNDSVD. Random starts draw
//! every entry of W and H from `√(mean(V)/k)·|N(0, 1)|` (scikit-learn's `init='random'`) with a
//! ChaCha8 generator seeded by the caller.

use faer::{Accum, MatMut, MatRef, Par, Side, linalg::matmul::matmul};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::error::{NmfError, Result};
use crate::matrix::{BLOCK, EnvelopeMatrix};

/// How a start is initialised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Init {
    /// NNDSVD: sparse, zeros kept (they stay zero under multiplicative updates).
    Nndsvd,
    /// NNDSVD with zeros filled with the mean of V (scikit-learn's default); the default.
    #[default]
    Nndsvda,
    /// Random, from a seed.
    Random,
}

/// Values below this are set to zero by NNDSVD (scikit-learn's `eps`).
const TRUNCATE: f64 = 1e-6;

/// Singular triplets below this fraction of the largest carry no direction: left at zero.
const RANK_TOLERANCE: f64 = 1e-10;

/// A start: `Wᵀ` (k × m column-major, i.e. W row-major) and H (k × n column-major).
pub(crate) struct Start {
    pub(crate) w_t: Vec<f64>,
    pub(crate) h: Vec<f64>,
}

/// NNDSVD (or NNDSVDa with `fill`) of V with k factors, k ≤ m.
pub(crate) fn nndsvd(v: &EnvelopeMatrix, k: usize, fill: bool) -> Result<Start> {
    let (m, n) = (v.n_groups(), v.n_samples());
    // V·Vᵀ by blocks, added in order.
    let partials: Vec<Vec<f64>> = v
        .data()
        .par_chunks(m * BLOCK)
        .map(|vb| {
            let vm = MatRef::from_column_major_slice(vb, m, vb.len() / m);
            let mut g = vec![0.0; m * m];
            matmul(
                MatMut::from_column_major_slice_mut(&mut g, m, m),
                Accum::Replace,
                vm,
                vm.transpose(),
                1.0,
                Par::Seq,
            );
            g
        })
        .collect();
    let mut g = vec![0.0; m * m];
    for p in &partials {
        for (a, b) in g.iter_mut().zip(p) {
            *a += b;
        }
    }
    let gm = MatRef::from_column_major_slice(&g, m, m);
    let eigen = gm
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| NmfError::Numerical(format!("eigen-decomposition of V·Vᵀ failed: {e:?}")))?;
    let values = eigen.S().column_vector();
    let vectors = eigen.U();
    // Largest first.
    let sigma: Vec<f64> = (0..k).map(|j| values[m - 1 - j].max(0.0).sqrt()).collect();
    let mut u = vec![0.0; k * m]; // u_j as rows: k × m column-major = Uᵀ
    for j in 0..k {
        for i in 0..m {
            u[i * k + j] = vectors[(i, m - 1 - j)];
        }
    }
    // Right vectors, unscaled: Y = Uᵀ·V (k × n), then divided by σ.
    let mut y = vec![0.0; k * n];
    let um = MatRef::from_column_major_slice(&u, k, m);
    y.par_chunks_mut(k * BLOCK)
        .zip(v.data().par_chunks(m * BLOCK))
        .for_each(|(yb, vb)| {
            let c = vb.len() / m;
            matmul(
                MatMut::from_column_major_slice_mut(yb, k, c),
                Accum::Replace,
                um,
                MatRef::from_column_major_slice(vb, m, c),
                1.0,
                Par::Seq,
            );
        });
    // Norms of the positive and negative parts of each right vector, by blocks.
    let norm_partials: Vec<Vec<[f64; 2]>> = y
        .par_chunks(k * BLOCK)
        .map(|yb| {
            let mut s = vec![[0.0; 2]; k];
            for col in yb.chunks_exact(k) {
                for (j, &x) in col.iter().enumerate() {
                    s[j][usize::from(x < 0.0)] += x * x;
                }
            }
            s
        })
        .collect();
    let mut y_norms = vec![[0.0f64; 2]; k];
    for p in &norm_partials {
        for (a, b) in y_norms.iter_mut().zip(p) {
            a[0] += b[0];
            a[1] += b[1];
        }
    }
    let mut w_t = vec![0.0; k * m];
    // Per factor: scale for W, scale for H, and which part (0 positive, 1 negative, 2 |x|).
    let mut plan = vec![(0.0, 0.0, 2usize); k];
    for j in 0..k {
        if sigma[j] <= RANK_TOLERANCE * sigma[0] || sigma[j] == 0.0 {
            continue;
        }
        if j == 0 {
            let s = sigma[0].sqrt();
            plan[0] = (s, s / sigma[0], 2);
            continue;
        }
        let mut x_norms = [0.0f64; 2];
        for i in 0..m {
            let x = u[i * k + j];
            x_norms[usize::from(x < 0.0)] += x * x;
        }
        let xn = [x_norms[0].sqrt(), x_norms[1].sqrt()];
        // ‖v‖ of the parts of Vᵀu / σ.
        let yn = [
            y_norms[j][0].sqrt() / sigma[j],
            y_norms[j][1].sqrt() / sigma[j],
        ];
        let (mp, mn) = (xn[0] * yn[0], xn[1] * yn[1]);
        let part = usize::from(mp <= mn);
        let mass = if part == 0 { mp } else { mn };
        if mass == 0.0 {
            continue;
        }
        let lambda = (sigma[j] * mass).sqrt();
        plan[j] = (lambda / xn[part], lambda / (yn[part] * sigma[j]), part);
    }
    let pick = |x: f64, part: usize| match part {
        0 => x.max(0.0),
        1 => (-x).max(0.0),
        _ => x.abs(),
    };
    let fill_value = v.mean();
    let finish = |x: f64| {
        let x = if x < TRUNCATE { 0.0 } else { x };
        if fill && x == 0.0 { fill_value } else { x }
    };
    for i in 0..m {
        for j in 0..k {
            let (sw, _, part) = plan[j];
            w_t[i * k + j] = finish(sw * pick(u[i * k + j], part));
        }
    }
    y.par_chunks_mut(k * BLOCK).for_each(|yb| {
        for col in yb.chunks_exact_mut(k) {
            for (j, x) in col.iter_mut().enumerate() {
                let (_, sh, part) = plan[j];
                *x = finish(sh * pick(*x, part));
            }
        }
    });
    Ok(Start { w_t, h: y })
}

/// A random start from `rng`.
pub(crate) fn random(v: &EnvelopeMatrix, k: usize, rng: &mut ChaCha8Rng) -> Start {
    let scale = (v.mean() / k as f64).sqrt();
    let mut draw = |len: usize| -> Vec<f64> {
        (0..len)
            .map(|_| scale * standard_normal(rng).abs())
            .collect()
    };
    let h = draw(k * v.n_samples());
    let w_t = draw(k * v.n_groups());
    Start { w_t, h }
}

/// The generator of start `index` for `seed`: one ChaCha8 stream per start, so starts are
/// independent of each other and of how many run in parallel.
pub(crate) fn start_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    rng
}

/// A standard normal draw (Box–Muller).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // u1 in (0, 1] so that ln(u1) is finite.
    let u1 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix(m: usize, n: usize) -> EnvelopeMatrix {
        let data = (0..m * n)
            .map(|e| (((e * 2_654_435_761) % 1000) as f64 / 1000.0).powi(2))
            .collect();
        EnvelopeMatrix::from_column_major((0..m).map(|i| format!("g{i}")).collect(), data).unwrap()
    }

    #[test]
    fn gram_svd_agrees_with_faer_svd() {
        let v = matrix(5, 3000);
        let k = 3;
        let start = nndsvd(&v, k, false).unwrap();
        let svd = v.as_mat().thin_svd().unwrap();
        let s = svd.S().column_vector();
        // First factor: sqrt(σ1)|u1| and sqrt(σ1)|v1|.
        for i in 0..5 {
            let expected = s[0].sqrt() * svd.U()[(i, 0)].abs();
            let got = start.w_t[i * k];
            assert!(
                (got - expected).abs() < 1e-8 * expected.max(1.0),
                "{got} {expected}"
            );
        }
        for j in (0..3000).step_by(97) {
            let expected = s[0].sqrt() * svd.V()[(j, 0)].abs();
            let got = start.h[j * k];
            let expected = if expected < TRUNCATE { 0.0 } else { expected };
            assert!((got - expected).abs() < 1e-8, "{got} {expected}");
        }
        assert!(
            start
                .w_t
                .iter()
                .chain(&start.h)
                .all(|x| *x >= 0.0 && x.is_finite())
        );
    }

    #[test]
    fn nndsvda_fills_zeros_and_rank_deficiency_is_safe() {
        // Rank one: every other triplet is empty.
        let row: Vec<f64> = (0..50).map(|j| j as f64).collect();
        let v = EnvelopeMatrix::from_rows(
            vec!["a".into(), "b".into(), "c".into()],
            &[
                row.clone(),
                row.iter().map(|x| 2.0 * x).collect(),
                row.clone(),
            ],
        )
        .unwrap();
        let a = nndsvd(&v, 3, true).unwrap();
        assert!(a.w_t.iter().chain(&a.h).all(|x| *x > 0.0 && x.is_finite()));
        let plain = nndsvd(&v, 3, false).unwrap();
        assert!(plain.h.iter().skip(1).step_by(3).all(|x| *x == 0.0));
    }

    #[test]
    fn random_starts_are_reproducible_and_distinct() {
        let v = matrix(4, 100);
        let a = random(&v, 2, &mut start_rng(7, 1));
        let b = random(&v, 2, &mut start_rng(7, 1));
        let c = random(&v, 2, &mut start_rng(7, 2));
        assert_eq!(a.h, b.h);
        assert_ne!(a.h, c.h);
        assert!(a.h.iter().all(|x| *x >= 0.0));
    }
}
