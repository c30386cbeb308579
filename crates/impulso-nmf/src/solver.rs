//! The alternating solvers and the passes over V they are made of.
//!
//! One iteration updates W from the products `V·Hᵀ` and `H·Hᵀ`, then H from `Wᵀ·V` and
//! `Wᵀ·W`. Every column of H depends only on the same column of V, so the H update streams
//! through V block by block ([`BLOCK`] samples): `Wᵀ·V_b` (faer), the update of each column of
//! `H_b`, and right away the block's share of the next iteration's `V·Hᵀ` and `H·Hᵀ` (faer).
//! V is read once per iteration, blocks run in parallel (rayon), and the partial products are
//! added in block order, so results do not depend on the number of threads.
//!
//! The update of one column x (a column of H, or a row of W) with gradient `G·x − a`:
//! * **HALS / coordinate descent** (Cichocki & Phan 2009; scikit-learn's `solver='cd'`): for
//!   t = 1..k in turn, `x_t ← max(0, x_t − (G·x − a)_t / G_tt)`;
//! * **multiplicative updates** (Lee & Seung 2001): `x_t ← x_t · a_t / (G·x)_t`, with a zero
//!   denominator replaced by ε = 2⁻²³ as scikit-learn does.
//!
//! Both return the projected-gradient violation Σ_t |pg_t| (pg_t = min(0, g_t) where x_t = 0,
//! else g_t), which scikit-learn's coordinate descent uses to stop.

use faer::{Accum, MatMut, MatRef, Par, linalg::matmul::matmul};
use rayon::prelude::*;

use crate::matrix::{BLOCK, EnvelopeMatrix, MIN_BLOCKS_PER_TASK};

/// The update rule of the alternating solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Hierarchical alternating least squares: exact coordinate descent, one factor at a time
    /// (scikit-learn's `solver='cd'`). Fast; the default.
    #[default]
    Hals,
    /// Lee & Seung's multiplicative updates: slow, kept for reference (the loss never rises).
    Multiplicative,
}

/// Denominator used by the multiplicative updates in place of an exact zero.
const MU_EPSILON: f64 = f32::EPSILON as f64;

/// Columns updated together: their coordinate-descent chains are independent, so running
/// them side by side (SIMD lanes) hides the latency of each chain.
const LANES: usize = 8;

/// One sweep over columns, run through pulp's dispatch so that the loops are compiled (and
/// auto-vectorised) for the best instruction set of the machine (AVX2 + FMA where present),
/// with no unsafe code here. Mul and add stay separate operations (Rust does not contract
/// them), so the numbers are the same on every machine.
struct Sweep<'a> {
    solver: Solver,
    x: &'a mut [f64],
    a: &'a [f64],
    gram: &'a [f64],
    k: usize,
    buffer: &'a mut Vec<f64>,
}

impl pulp::WithSimd for Sweep<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        let Sweep {
            solver,
            x,
            a,
            gram,
            k,
            buffer,
        } = self;
        buffer.resize(2 * k * LANES, 0.0);
        let mut violation = 0.0;
        let mut xs = x.chunks_exact_mut(k * LANES);
        let mut as_ = a.chunks_exact(k * LANES);
        for (xb, ab) in (&mut xs).zip(&mut as_) {
            violation += solver.update_lanes::<LANES>(xb, ab, gram, k, buffer);
        }
        for (xc, ac) in xs
            .into_remainder()
            .chunks_exact_mut(k)
            .zip(as_.remainder().chunks_exact(k))
        {
            violation += solver.update_lanes::<1>(xc, ac, gram, k, buffer);
        }
        violation
    }
}

impl Solver {
    /// Updates every column of `x` (k × c column-major) for the gradient `gram·x − a`
    /// (`a` k × c too); returns the sum of the violations at the start of each update.
    /// `buffer` is scratch space, reused between calls.
    fn update_columns(
        self,
        x: &mut [f64],
        a: &[f64],
        gram: &[f64],
        k: usize,
        buffer: &mut Vec<f64>,
    ) -> f64 {
        pulp::Arch::new().dispatch(Sweep {
            solver: self,
            x,
            a,
            gram,
            k,
            buffer,
        })
    }

    /// Updates L columns (k × L column-major) side by side; `buffer` holds ≥ 2kL values.
    #[inline(always)]
    fn update_lanes<const L: usize>(
        self,
        x: &mut [f64],
        a: &[f64],
        gram: &[f64],
        k: usize,
        buffer: &mut [f64],
    ) -> f64 {
        // Coordinate-major copies: lane c of coordinate t at [t * L + c].
        let (xs, rest) = buffer.split_at_mut(k * L);
        let denominators = &mut rest[..k * L];
        for c in 0..L {
            for t in 0..k {
                xs[t * L + c] = x[c * k + t];
            }
        }
        let mut violation = [0.0; L];
        match self {
            Solver::Hals => {
                for t in 0..k {
                    let column = &gram[t * k..(t + 1) * k];
                    let mut grad = [0.0; L];
                    for c in 0..L {
                        grad[c] = -a[c * k + t];
                    }
                    for (r, &g) in column.iter().enumerate() {
                        let xr = &xs[r * L..(r + 1) * L];
                        for c in 0..L {
                            grad[c] += g * xr[c];
                        }
                    }
                    let hess = column[t];
                    let xt = &mut xs[t * L..(t + 1) * L];
                    for c in 0..L {
                        violation[c] += projected(xt[c], grad[c]);
                    }
                    if hess != 0.0 {
                        for c in 0..L {
                            xt[c] = (xt[c] - grad[c] / hess).max(0.0);
                        }
                    }
                }
            }
            Solver::Multiplicative => {
                denominators.fill(0.0);
                for t in 0..k {
                    let column = &gram[t * k..(t + 1) * k];
                    let d = &mut denominators[t * L..(t + 1) * L];
                    for (r, &g) in column.iter().enumerate() {
                        let xr = &xs[r * L..(r + 1) * L];
                        for c in 0..L {
                            d[c] += g * xr[c];
                        }
                    }
                    for c in 0..L {
                        violation[c] += projected(xs[t * L + c], d[c] - a[c * k + t]);
                        if d[c] == 0.0 {
                            d[c] = MU_EPSILON;
                        }
                    }
                }
                for t in 0..k {
                    for c in 0..L {
                        xs[t * L + c] *= a[c * k + t] / denominators[t * L + c];
                    }
                }
            }
        }
        for c in 0..L {
            for t in 0..k {
                x[c * k + t] = xs[t * L + c];
            }
        }
        violation.iter().sum()
    }
}

/// |projected gradient|: at a zero coordinate only a negative gradient counts.
#[inline(always)]
fn projected(x: f64, grad: f64) -> f64 {
    let g = if x == 0.0 && grad > 0.0 { 0.0 } else { grad };
    g.abs()
}

/// `x·xᵀ` of a column-major k × c matrix: k × k, exactly symmetric.
pub(crate) fn gram(x: &[f64], k: usize) -> Vec<f64> {
    let c = x.len() / k;
    let xm = MatRef::from_column_major_slice(x, k, c);
    let mut g = vec![0.0; k * k];
    matmul(
        MatMut::from_column_major_slice_mut(&mut g, k, k),
        Accum::Replace,
        xm,
        xm.transpose(),
        1.0,
        Par::Seq,
    );
    for t in 0..k {
        for r in 0..t {
            g[r * k + t] = g[t * k + r];
        }
    }
    g
}

/// Products gathered over one pass: `H·Vᵀ` (k × m, column i = row i of `V·Hᵀ`), `H·Hᵀ`
/// (k × k) and the violation of the H update.
#[derive(Debug, Clone)]
pub(crate) struct Products {
    pub(crate) hvt: Vec<f64>,
    pub(crate) hht: Vec<f64>,
    pub(crate) violation: f64,
}

impl Products {
    fn zeros(k: usize, m: usize) -> Self {
        Products {
            hvt: vec![0.0; k * m],
            hht: vec![0.0; k * k],
            violation: 0.0,
        }
    }

    fn add(mut self, other: &Products) -> Self {
        for (a, b) in self.hvt.iter_mut().zip(&other.hvt) {
            *a += b;
        }
        for (a, b) in self.hht.iter_mut().zip(&other.hht) {
            *a += b;
        }
        self.violation += other.violation;
        self
    }
}

/// The H update of one iteration: W (as `Wᵀ`, k × m column-major, i.e. W row-major), its
/// Gram matrix and the rule.
#[derive(Debug, Clone, Copy)]
pub(crate) struct HUpdate<'a> {
    pub(crate) w_t: &'a [f64],
    pub(crate) gram_w: &'a [f64],
    pub(crate) solver: Solver,
}

/// One pass over V: updates H when `update` is given, and returns the products of the (new)
/// H needed by the next W update.
pub(crate) fn block_pass(
    v: &EnvelopeMatrix,
    h: &mut [f64],
    k: usize,
    update: Option<HUpdate<'_>>,
) -> Products {
    let m = v.n_groups();
    let partials: Vec<Products> = h
        .par_chunks_mut(k * BLOCK)
        .zip(v.data().par_chunks(m * BLOCK))
        .with_min_len(MIN_BLOCKS_PER_TASK)
        .map_init(
            || (Vec::new(), Vec::new()),
            |(scratch, buffer): &mut (Vec<f64>, Vec<f64>), (hb, vb)| {
                let c = vb.len() / m;
                let vm = MatRef::from_column_major_slice(vb, m, c);
                let mut violation = 0.0;
                if let Some(u) = update {
                    scratch.resize(k * c, 0.0);
                    matmul(
                        MatMut::from_column_major_slice_mut(scratch, k, c),
                        Accum::Replace,
                        MatRef::from_column_major_slice(u.w_t, k, m),
                        vm,
                        1.0,
                        Par::Seq,
                    );
                    violation += u.solver.update_columns(hb, scratch, u.gram_w, k, buffer);
                }
                let hm = MatRef::from_column_major_slice(hb, k, c);
                let mut hvt = vec![0.0; k * m];
                matmul(
                    MatMut::from_column_major_slice_mut(&mut hvt, k, m),
                    Accum::Replace,
                    hm,
                    vm.transpose(),
                    1.0,
                    Par::Seq,
                );
                Products {
                    hvt,
                    hht: gram(hb, k),
                    violation,
                }
            },
        )
        .collect();
    let mut total = partials
        .iter()
        .fold(Products::zeros(k, m), |acc, p| acc.add(p));
    symmetrise(&mut total.hht, k);
    total
}

fn symmetrise(g: &mut [f64], k: usize) {
    for t in 0..k {
        for r in 0..t {
            let mean = 0.5 * (g[t * k + r] + g[r * k + t]);
            g[t * k + r] = mean;
            g[r * k + t] = mean;
        }
    }
}

/// ‖V − W·H‖²_F computed from the residual itself (no cancellation).
pub(crate) fn residual_sum_of_squares(v: &EnvelopeMatrix, w_t: &[f64], h: &[f64], k: usize) -> f64 {
    let m = v.n_groups();
    let w = MatRef::from_column_major_slice(w_t, k, m).transpose();
    let partials: Vec<f64> = h
        .par_chunks(k * BLOCK)
        .zip(v.data().par_chunks(m * BLOCK))
        .with_min_len(MIN_BLOCKS_PER_TASK)
        .map(|(hb, vb)| {
            let c = vb.len() / m;
            let mut wh = vec![0.0; m * c];
            matmul(
                MatMut::from_column_major_slice_mut(&mut wh, m, c),
                Accum::Replace,
                w,
                MatRef::from_column_major_slice(hb, k, c),
                1.0,
                Par::Seq,
            );
            wh.iter().zip(vb).map(|(p, x)| (x - p) * (x - p)).sum()
        })
        .collect();
    partials.iter().sum()
}

/// `‖V‖² − 2⟨W, V·Hᵀ⟩ + ⟨Wᵀ·W, H·Hᵀ⟩`: the loss from the products, in O(mk + k²).
pub(crate) fn loss_from_products(
    v: &EnvelopeMatrix,
    w_t: &[f64],
    gram_w: &[f64],
    products: &Products,
) -> f64 {
    let cross: f64 = w_t.iter().zip(&products.hvt).map(|(a, b)| a * b).sum();
    let quadratic: f64 = gram_w.iter().zip(&products.hht).map(|(a, b)| a * b).sum();
    (v.sum_of_squares() - 2.0 * cross + quadratic).max(0.0)
}

/// When to stop iterating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stopping {
    /// Stop when the loss fell by less than `tol` of its previous value over one iteration,
    /// `(L_{t−1} − L_t) / L_{t−1} < tol` (the default, with `tol` = 1e-6).
    RelativeLoss {
        /// The tolerance, in [0, 1).
        tol: f64,
    },
    /// scikit-learn's rule for `solver='cd'`: stop when the projected-gradient violation of
    /// an iteration is at most `tol` times that of the first iteration.
    Violation {
        /// The tolerance, in [0, 1).
        tol: f64,
    },
}

impl Default for Stopping {
    fn default() -> Self {
        Stopping::RelativeLoss { tol: 1e-6 }
    }
}

impl Stopping {
    /// The tolerance of either rule.
    pub fn tolerance(&self) -> f64 {
        match *self {
            Stopping::RelativeLoss { tol } | Stopping::Violation { tol } => tol,
        }
    }
}

/// What one run of the solver reached.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Run {
    pub(crate) iterations: usize,
    pub(crate) converged: bool,
    /// The loss after each iteration (from the products).
    pub(crate) history: Vec<f64>,
}

/// Iterates from (W, H) until `stopping` or `max_iterations`.
pub(crate) fn iterate(
    v: &EnvelopeMatrix,
    w_t: &mut [f64],
    h: &mut [f64],
    k: usize,
    solver: Solver,
    stopping: Stopping,
    max_iterations: usize,
) -> Run {
    let mut products = block_pass(v, h, k, None);
    let mut previous = loss_from_products(v, w_t, &gram(w_t, k), &products);
    let mut first_violation = None;
    let mut buffer = Vec::new();
    let mut history = Vec::new();
    let floor = 1e-15 * v.sum_of_squares();
    for iteration in 1..=max_iterations {
        let mut violation =
            solver.update_columns(w_t, &products.hvt, &products.hht, k, &mut buffer);
        let gram_w = gram(w_t, k);
        let update = HUpdate {
            w_t,
            gram_w: &gram_w,
            solver,
        };
        products = block_pass(v, h, k, Some(update));
        violation += products.violation;
        let loss = loss_from_products(v, w_t, &gram_w, &products);
        history.push(loss);
        let done = loss <= floor
            || match stopping {
                Stopping::RelativeLoss { tol } => (previous - loss) < tol * previous,
                Stopping::Violation { tol } => {
                    let first = *first_violation.get_or_insert(violation);
                    first == 0.0 || violation <= tol * first
                }
            };
        previous = loss;
        if done {
            return Run {
                iterations: iteration,
                converged: true,
                history,
            };
        }
    }
    Run {
        iterations: max_iterations,
        converged: false,
        history,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hals_column_update_solves_a_nonnegative_least_squares_step() {
        // G = I: one sweep gives max(0, a).
        let gram = [1.0, 0.0, 0.0, 1.0];
        let mut x = [0.5, 0.5];
        let v = Solver::Hals.update_columns(&mut x, &[2.0, -1.0], &gram, 2, &mut Vec::new());
        assert_eq!(x, [2.0, 0.0]);
        assert_eq!(v, 1.5 + 1.5);
        // At the optimum the violation is zero.
        assert_eq!(
            Solver::Hals.update_columns(&mut x, &[2.0, -1.0], &gram, 2, &mut Vec::new()),
            0.0
        );
    }

    #[test]
    fn multiplicative_update_and_zero_denominator() {
        let gram = [2.0, 0.0, 0.0, 0.0];
        let mut x = [1.0, 1.0];
        Solver::Multiplicative.update_columns(&mut x, &[4.0, 0.0], &gram, 2, &mut Vec::new());
        assert_eq!(x, [2.0, 0.0]);
    }

    #[test]
    fn lanes_give_the_same_numbers_as_one_column_at_a_time() {
        let k = 3;
        let gram = [2.0, 0.3, 0.1, 0.3, 1.5, 0.2, 0.1, 0.2, 1.0];
        let n = 2 * LANES + 5;
        let a: Vec<f64> = (0..k * n)
            .map(|e| ((e * 37) % 11) as f64 / 5.0 - 0.5)
            .collect();
        for solver in [Solver::Hals, Solver::Multiplicative] {
            let x0: Vec<f64> = (0..k * n).map(|e| ((e * 13) % 7) as f64 / 7.0).collect();
            let mut together = x0.clone();
            let v = solver.update_columns(&mut together, &a, &gram, k, &mut Vec::new());
            let mut alone = x0.clone();
            let mut w = 0.0;
            for (x, ac) in alone.chunks_exact_mut(k).zip(a.chunks_exact(k)) {
                w += solver.update_lanes::<1>(x, ac, &gram, k, &mut [0.0; 6]);
            }
            assert_eq!(together, alone);
            assert!((v - w).abs() < 1e-12 * w);
        }
    }

    #[test]
    fn products_match_a_direct_computation_across_blocks() {
        let (m, n, k) = (3, 2 * BLOCK + 17, 2);
        let data: Vec<f64> = (0..m * n)
            .map(|e| ((e * 7919) % 101) as f64 / 100.0)
            .collect();
        let v = EnvelopeMatrix::from_column_major(vec!["a".into(), "b".into(), "c".into()], data)
            .unwrap();
        let mut h: Vec<f64> = (0..k * n)
            .map(|e| ((e * 104_729) % 89) as f64 / 89.0)
            .collect();
        let p = block_pass(&v, &mut h, k, None);
        for t in 0..k {
            for i in 0..m {
                let direct: f64 = (0..n).map(|j| h[j * k + t] * v.get(i, j)).sum();
                assert!((p.hvt[i * k + t] - direct).abs() < 1e-9 * direct.abs().max(1.0));
            }
        }
        let w_t = vec![0.3, 0.1, 0.2, 0.5, 0.0, 0.7];
        let exact = residual_sum_of_squares(&v, &w_t, &h, k);
        let from_products = loss_from_products(&v, &w_t, &gram(&w_t, k), &p);
        assert!(
            (exact - from_products).abs() < 1e-9 * exact,
            "{exact} {from_products}"
        );
    }
}
