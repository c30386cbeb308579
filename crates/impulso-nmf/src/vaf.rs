//! Variance accounted for, the VAF-vs-k curve and the choice of k (SPEC §4).
//!
//! `VAF = 1 − ‖V − W·H‖²_F / ‖V‖²_F` (uncentred, as in the synergy literature and the paper's
//! "1 − SSE/TSS"); the centred variant divides by `Σ_i Σ_t (v_it − v̄_i)²`, the spread about each
//! muscle group's mean (d'Avella et al. 2003's R²). k is the smallest number of factors whose
//! VAF reaches the threshold (0.80 in the paper, after Gizzi et al. 2011).

use crate::error::{NmfError, Result};
use crate::factorise::{Factorisation, NmfSettings};
use crate::matrix::EnvelopeMatrix;

/// The paper's threshold.
pub const DEFAULT_THRESHOLD: f64 = 0.80;

/// One point of the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VafPoint {
    /// Number of factors.
    pub rank: usize,
    /// Uncentred VAF.
    pub vaf: f64,
    /// Centred VAF.
    pub vaf_centred: f64,
    /// Iterations of the kept start.
    pub iterations: usize,
    /// Whether the kept start converged before the iteration limit.
    pub converged: bool,
}

impl VafPoint {
    fn of(f: &Factorisation) -> Self {
        VafPoint {
            rank: f.rank(),
            vaf: f.vaf,
            vaf_centred: f.vaf_centred,
            iterations: f.iterations,
            converged: f.converged,
        }
    }
}

/// How k is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RankChoice {
    /// This many factors.
    Fixed(usize),
    /// The smallest k whose uncentred VAF reaches this threshold, in (0, 1].
    Threshold(f64),
}

/// The curve k = 1..m and the factorisation of the chosen k.
#[derive(Debug, Clone, PartialEq)]
pub struct RankSelection {
    /// VAF for every k = 1..m.
    pub curve: Vec<VafPoint>,
    /// The chosen factorisation.
    pub chosen: Factorisation,
    /// False when no k reached the threshold (then k = m is chosen).
    pub threshold_reached: bool,
}

/// Factorises V for k = 1..m with `template`'s settings (its rank is ignored), calling
/// `progress` after each k, and keeps the factorisation that `choice` selects.
pub fn select_rank(
    v: &EnvelopeMatrix,
    template: &NmfSettings,
    choice: RankChoice,
    mut progress: impl FnMut(&VafPoint),
) -> Result<RankSelection> {
    let m = v.n_groups().min(v.n_samples());
    match choice {
        RankChoice::Fixed(k) if k == 0 || k > m => {
            return Err(NmfError::invalid(
                "k",
                k,
                format!("must be in 1..={m} (the number of muscle groups)"),
            ));
        }
        RankChoice::Threshold(t) if !(t.is_finite() && t > 0.0 && t <= 1.0) => {
            return Err(NmfError::invalid("VAF threshold", t, "must be in (0, 1]"));
        }
        _ => {}
    }
    let mut curve = Vec::with_capacity(m);
    let mut chosen: Option<Factorisation> = None;
    let mut last: Option<Factorisation> = None;
    for k in 1..=m {
        let settings = NmfSettings {
            rank: k,
            ..*template
        };
        let f = settings.check()?.factorise(v)?;
        let point = VafPoint::of(&f);
        progress(&point);
        curve.push(point);
        let keep = match choice {
            RankChoice::Fixed(r) => r == k,
            RankChoice::Threshold(t) => chosen.is_none() && f.vaf >= t,
        };
        if keep {
            chosen = Some(f);
        } else if k == m {
            last = Some(f);
        }
    }
    let threshold_reached = chosen.is_some();
    let chosen = chosen
        .or(last)
        .ok_or_else(|| NmfError::Empty("the VAF curve".into()))?;
    Ok(RankSelection {
        curve,
        chosen,
        threshold_reached,
    })
}

/// The smallest k of `curve` whose VAF reaches `threshold`.
pub fn smallest_rank(curve: &[VafPoint], threshold: f64) -> Option<usize> {
    curve.iter().find(|p| p.vaf >= threshold).map(|p| p.rank)
}
