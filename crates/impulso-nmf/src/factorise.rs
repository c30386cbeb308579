//! Settings (validated once, linfa's `Params` → `check()` pattern), several starts keeping the
//! best, and the result: W, H, the loss and the VAF.

use rayon::prelude::*;

use crate::error::{NmfError, Result};
use crate::init::{Init, Start, nndsvd, random, start_rng};
use crate::matrix::{BLOCK, EnvelopeMatrix};
use crate::solver::{Solver, Stopping, iterate, residual_sum_of_squares};

/// The settings of a factorisation, as the user gives them; [`NmfSettings::check`] validates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NmfSettings {
    /// Number of factors k (synergies), 1 ≤ k ≤ number of muscle groups for NNDSVD starts.
    pub rank: usize,
    /// The update rule.
    pub solver: Solver,
    /// The first start's initialisation. When it is NNDSVD(a), the other starts are random.
    pub init: Init,
    /// Number of starts (≥ 1); the one with the lowest loss is kept.
    pub starts: usize,
    /// Seed of the random starts (start s uses ChaCha8 stream s of this seed).
    pub seed: u64,
    /// When to stop.
    pub stopping: Stopping,
    /// Most iterations per start.
    pub max_iterations: usize,
}

impl NmfSettings {
    /// Defaults for `rank` factors: HALS, NNDSVDa then 3 random starts (4 in all), seed 0,
    /// relative loss change 1e-6, at most 1000 iterations.
    pub fn new(rank: usize) -> Self {
        NmfSettings {
            rank,
            solver: Solver::Hals,
            init: Init::Nndsvda,
            starts: 4,
            seed: 0,
            stopping: Stopping::default(),
            max_iterations: 1000,
        }
    }

    /// scikit-learn's `NMF(n_components=rank, init='nndsvda', solver='cd', tol=tol,
    /// max_iter=max_iter)`: one NNDSVDa start, the violation rule.
    pub fn like_scikit_learn(rank: usize, tol: f64, max_iterations: usize) -> Self {
        NmfSettings {
            starts: 1,
            stopping: Stopping::Violation { tol },
            max_iterations,
            ..Self::new(rank)
        }
    }

    /// Validates every field.
    pub fn check(&self) -> Result<Nmf> {
        if self.rank == 0 {
            return Err(NmfError::invalid("rank", self.rank, "must be at least 1"));
        }
        if !(1..=10_000).contains(&self.starts) {
            return Err(NmfError::invalid(
                "starts",
                self.starts,
                "must be in 1..=10000",
            ));
        }
        let tol = self.stopping.tolerance();
        if !(tol.is_finite() && (0.0..1.0).contains(&tol)) {
            return Err(NmfError::invalid("tolerance", tol, "must be in [0, 1)"));
        }
        if self.max_iterations == 0 {
            return Err(NmfError::invalid(
                "max_iterations",
                self.max_iterations,
                "must be at least 1",
            ));
        }
        Ok(Nmf { settings: *self })
    }
}

/// Validated settings: factorises matrices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nmf {
    settings: NmfSettings,
}

impl Nmf {
    /// The settings.
    pub fn settings(&self) -> &NmfSettings {
        &self.settings
    }

    /// Factorises V ≈ W·H: every start (in parallel), the best kept (lowest loss; the first
    /// on a tie), scaled so that each row of H has unit norm.
    pub fn factorise(&self, v: &EnvelopeMatrix) -> Result<Factorisation> {
        let s = &self.settings;
        let (m, n, k) = (v.n_groups(), v.n_samples(), s.rank);
        if v.sum_of_squares() == 0.0 {
            return Err(NmfError::AllZero);
        }
        if s.init != Init::Random && k > m.min(n) {
            return Err(NmfError::invalid(
                "rank",
                k,
                format!(
                    "NNDSVD needs rank <= min(muscle groups, samples) = {}",
                    m.min(n)
                ),
            ));
        }
        let runs: Vec<Result<Factorisation>> = (0..s.starts)
            .into_par_iter()
            .map(|index| self.run_start(v, index))
            .collect();
        let mut best: Option<Factorisation> = None;
        for run in runs {
            let run = run?;
            if best.as_ref().is_none_or(|b| run.sse < b.sse) {
                best = Some(run);
            }
        }
        let mut best = best.ok_or_else(|| NmfError::Empty("the list of starts".into()))?;
        best.unit_activations();
        Ok(best)
    }

    fn run_start(&self, v: &EnvelopeMatrix, index: usize) -> Result<Factorisation> {
        let s = &self.settings;
        let k = s.rank;
        let init = if index == 0 { s.init } else { Init::Random };
        let Start { mut w_t, mut h } = match init {
            Init::Nndsvd => nndsvd(v, k, false)?,
            Init::Nndsvda => nndsvd(v, k, true)?,
            Init::Random => random(v, k, &mut start_rng(s.seed, index)),
        };
        let run = iterate(
            v,
            &mut w_t,
            &mut h,
            k,
            s.solver,
            s.stopping,
            s.max_iterations,
        );
        let sse = residual_sum_of_squares(v, &w_t, &h, k);
        if !sse.is_finite() {
            return Err(NmfError::NonFinite {
                what: format!("the residual of start {index}"),
                group: 0,
                sample: 0,
                value: sse,
            });
        }
        Ok(Factorisation {
            groups: v.groups().to_vec(),
            rank: k,
            weights: w_t,
            activations: h,
            sse,
            vaf: 1.0 - sse / v.sum_of_squares(),
            vaf_centred: if v.centred_sum_of_squares() > 0.0 {
                1.0 - sse / v.centred_sum_of_squares()
            } else {
                f64::NEG_INFINITY
            },
            iterations: run.iterations,
            converged: run.converged,
            start: index,
            init,
            history: run.history,
        })
    }
}

/// V ≈ W·H: m × k weights (synergy vectors) and k × n activations (non-negative factors).
#[derive(Debug, Clone, PartialEq)]
pub struct Factorisation {
    groups: Vec<String>,
    rank: usize,
    /// W row-major (m × k).
    weights: Vec<f64>,
    /// H column-major (k × n).
    activations: Vec<f64>,
    /// ‖V − W·H‖²_F.
    pub sse: f64,
    /// Uncentred VAF, 1 − SSE/‖V‖² (SPEC §4).
    pub vaf: f64,
    /// Centred VAF, 1 − SSE/Σ(v − v̄_group)² (−∞ when V is constant per group).
    pub vaf_centred: f64,
    /// Iterations of the kept start.
    pub iterations: usize,
    /// False when the kept start stopped at the iteration limit.
    pub converged: bool,
    /// Which start was kept (0 is the NNDSVD(a) one unless the init is random).
    pub start: usize,
    /// How the kept start was initialised.
    pub init: Init,
    /// Loss after each iteration of the kept start.
    pub history: Vec<f64>,
}

impl Factorisation {
    /// Builds a factorisation from W (`weights[i][j]`, m × k) and H (`activations[j]`, k rows
    /// of n samples), e.g. to analyse published or planted synergies; the VAF is computed
    /// against V.
    pub fn from_parts(
        v: &EnvelopeMatrix,
        weights: &[Vec<f64>],
        activations: &[Vec<f64>],
    ) -> Result<Self> {
        let (m, n) = (v.n_groups(), v.n_samples());
        let k = activations.len();
        if k == 0 {
            return Err(NmfError::Empty("the activations".into()));
        }
        if weights.len() != m || weights.iter().any(|w| w.len() != k) {
            return Err(NmfError::Shape {
                what: "weights".into(),
                expected: format!("{m} × {k}"),
                found: format!("{} rows", weights.len()),
            });
        }
        if activations.iter().any(|a| a.len() != n) {
            return Err(NmfError::Shape {
                what: "activations".into(),
                expected: format!("{k} × {n}"),
                found: "rows of other lengths".into(),
            });
        }
        let w_t: Vec<f64> = weights.iter().flatten().copied().collect();
        let mut h = vec![0.0; k * n];
        for (j, row) in activations.iter().enumerate() {
            for (t, &x) in row.iter().enumerate() {
                h[t * k + j] = x;
            }
        }
        if let Some(e) = w_t
            .iter()
            .chain(&h)
            .position(|x| !x.is_finite() || *x < 0.0)
        {
            return Err(NmfError::invalid(
                "factors",
                format!("entry {e}"),
                "W and H must be finite and >= 0",
            ));
        }
        let sse = residual_sum_of_squares(v, &w_t, &h, k);
        Ok(Factorisation {
            groups: v.groups().to_vec(),
            rank: k,
            weights: w_t,
            activations: h,
            sse,
            vaf: 1.0 - sse / v.sum_of_squares(),
            vaf_centred: 1.0 - sse / v.centred_sum_of_squares(),
            iterations: 0,
            converged: true,
            start: 0,
            init: Init::Random,
            history: Vec::new(),
        })
    }

    /// Number of factors k.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The muscle groups (rows of W).
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    /// Number of samples n.
    pub fn n_samples(&self) -> usize {
        self.activations.len() / self.rank
    }

    /// W_ij: the weight of factor `factor` in muscle group `group`.
    pub fn weight(&self, group: usize, factor: usize) -> f64 {
        self.weights[group * self.rank + factor]
    }

    /// The k weights of one muscle group (a row of W).
    pub fn group_weights(&self, group: usize) -> &[f64] {
        &self.weights[group * self.rank..(group + 1) * self.rank]
    }

    /// W as rows (`[group][factor]`).
    pub fn weights(&self) -> Vec<Vec<f64>> {
        self.weights
            .chunks_exact(self.rank)
            .map(<[f64]>::to_vec)
            .collect()
    }

    /// One factor over the samples (a row of H).
    pub fn activation(&self, factor: usize) -> Vec<f64> {
        self.activations
            .iter()
            .skip(factor)
            .step_by(self.rank)
            .copied()
            .collect()
    }

    /// The k factors at one sample (a column of H).
    pub fn activations_at(&self, sample: usize) -> &[f64] {
        &self.activations[sample * self.rank..(sample + 1) * self.rank]
    }

    /// The peak of each factor, `max_t H_j(t)`.
    pub fn activation_peaks(&self) -> Vec<f64> {
        let mut peaks = vec![0.0f64; self.rank];
        for column in self.activations.chunks_exact(self.rank) {
            for (p, &x) in peaks.iter_mut().zip(column) {
                *p = p.max(x);
            }
        }
        peaks
    }

    /// Rescales W·D, D⁻¹·H so that each row of H has unit Euclidean norm (MATLAB `nnmf`'s
    /// convention; a zero row is left alone and its weights set to zero).
    pub fn unit_activations(&mut self) {
        let k = self.rank;
        let partials: Vec<Vec<f64>> = self
            .activations
            .par_chunks(k * BLOCK)
            .map(|hb| {
                let mut s = vec![0.0; k];
                for col in hb.chunks_exact(k) {
                    for (a, x) in s.iter_mut().zip(col) {
                        *a += x * x;
                    }
                }
                s
            })
            .collect();
        let mut norms = vec![0.0; k];
        for p in &partials {
            for (a, b) in norms.iter_mut().zip(p) {
                *a += b;
            }
        }
        let scale: Vec<f64> = norms.iter().map(|s| s.sqrt()).collect();
        self.scale_factors(&scale);
    }

    /// Multiplies W's column j by `d[j]` and divides H's row j by it (a zero `d[j]` zeroes
    /// W's column j). The product W·H, and so the VAF, is unchanged.
    pub fn scale_factors(&mut self, d: &[f64]) {
        let k = self.rank;
        for row in self.weights.chunks_exact_mut(k) {
            for (w, s) in row.iter_mut().zip(d) {
                *w *= s;
            }
        }
        let inverse: Vec<f64> = d
            .iter()
            .map(|s| if *s > 0.0 { 1.0 / s } else { 1.0 })
            .collect();
        self.activations.par_chunks_mut(k * BLOCK).for_each(|hb| {
            for col in hb.chunks_exact_mut(k) {
                for (x, s) in col.iter_mut().zip(&inverse) {
                    *x *= s;
                }
            }
        });
    }

    /// Puts the factors in the order `order` (a permutation of 0..k: factor `order[0]` first).
    pub fn reorder(&mut self, order: &[usize]) -> Result<()> {
        let k = self.rank;
        let mut seen = vec![false; k];
        if order.len() != k
            || order
                .iter()
                .any(|&j| j >= k || std::mem::replace(&mut seen[j], true))
        {
            return Err(NmfError::invalid(
                "order",
                format!("{order:?}"),
                format!("must be a permutation of 0..{k}"),
            ));
        }
        let permute = |x: &mut [f64]| {
            let copy = x.to_vec();
            for (slot, &j) in x.iter_mut().zip(order) {
                *slot = copy[j];
            }
        };
        self.weights.chunks_exact_mut(k).for_each(permute);
        self.activations
            .par_chunks_mut(k * BLOCK)
            .for_each(|hb| hb.chunks_exact_mut(k).for_each(permute));
        Ok(())
    }

    /// The phase (sample within the cycle, 0-based) at which the mean cycle of each factor
    /// peaks, when H is a concatenation of cycles of `period` samples (time-normalised
    /// stances).
    pub fn peak_phase(&self, period: usize) -> Result<Vec<usize>> {
        let n = self.n_samples();
        if period == 0 || !n.is_multiple_of(period) {
            return Err(NmfError::invalid(
                "period",
                period,
                format!("must divide the number of samples ({n})"),
            ));
        }
        let k = self.rank;
        let mut mean = vec![0.0; k * period];
        for (t, col) in self.activations.chunks_exact(k).enumerate() {
            let p = t % period;
            for (j, &x) in col.iter().enumerate() {
                mean[j * period + p] += x;
            }
        }
        Ok((0..k)
            .map(|j| {
                let cycle = &mean[j * period..(j + 1) * period];
                (0..period).fold(0, |best, p| if cycle[p] > cycle[best] { p } else { best })
            })
            .collect())
    }

    /// Orders the factors by the phase of their mean-cycle peak (paper: XP1 … XP5 peak from
    /// early to late stance); ties keep their order.
    pub fn order_by_peak_phase(&mut self, period: usize) -> Result<()> {
        let phase = self.peak_phase(period)?;
        let mut order: Vec<usize> = (0..self.rank).collect();
        order.sort_by_key(|&j| phase[j]);
        self.reorder(&order)
    }

    /// Orders the factors by decreasing energy `‖w_j‖²·‖h_j‖²`.
    pub fn order_by_energy(&mut self) -> Result<()> {
        let k = self.rank;
        let mut energy = vec![0.0; k];
        let mut wn = vec![0.0; k];
        for row in self.weights.chunks_exact(k) {
            for (a, w) in wn.iter_mut().zip(row) {
                *a += w * w;
            }
        }
        for col in self.activations.chunks_exact(k) {
            for (j, x) in col.iter().enumerate() {
                energy[j] += x * x;
            }
        }
        for (e, w) in energy.iter_mut().zip(&wn) {
            *e *= w;
        }
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &b| energy[b].total_cmp(&energy[a]).then(a.cmp(&b)));
        self.reorder(&order)
    }
}
