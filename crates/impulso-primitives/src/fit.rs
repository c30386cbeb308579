//! Fitting Eq. 1 to an averaged factor by minimum RMSE: simulated annealing (Goffe et al. 1994,
//! as the paper) over a box that keeps one impulse inside the stance, then a Nelder–Mead
//! polish; and, for a factor one Gaussian does not describe, the same fit with two impulses.
//!
//! The curve fitted is the excitation the model will use, `clamp(g(t), 0, 1)`, so the RMSE, R²
//! and NRMSD reported are those of the primitive as used.

use crate::error::{PrimitivesError, Result};
use crate::gaussian::{Gaussian, Impulse, TwoGaussians, bell};
use impulso_anneal::{
    AnnealParams, Annealer, Bounds, Control, InitialSteps, NelderMeadParams, NelderMeadSettings,
    Objective, nelder_mead,
};
use impulso_core::metrics::{Agreement, NRMSD_ACCEPTABLE, R2_ACCEPTABLE, rmse};

/// Settings of the fit, unchecked; [`FitParams::check`] validates them.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct FitParams {
    /// Narrowest bell, `c` in % of stance (> 0).
    pub min_width: f64,
    /// Widest bell, `c` in % of stance: 25 keeps ±2c within one stance length, so the curve
    /// stays one impulse rather than a ramp.
    pub max_width: f64,
    /// Starting temperature of the annealer, as a fraction of the factor's peak.
    pub initial_temperature: f64,
    /// `r_T`.
    pub temperature_reduction: f64,
    /// `N_S`.
    pub cycles_per_step_adjustment: usize,
    /// `N_T`.
    pub step_adjustments_per_temperature: usize,
    /// `ε`, as a fraction of the factor's peak.
    pub tolerance: f64,
    /// `N_ε`.
    pub tolerance_temperatures: usize,
    /// Evaluation budget of the annealer.
    pub max_evaluations: u64,
    /// Seed of the annealer.
    pub seed: u64,
    /// Independent annealing chains (ChaCha streams 0, 1, …); the best one is polished. One
    /// chain can settle in a poorer basin of a two-impulse fit; a few make the result
    /// robust to the seed.
    pub chains: u32,
    /// The local polish after the annealer.
    pub polish: NelderMeadParams,
    /// A single Gaussian describes a factor when its R² is at least this …
    pub min_r2: f64,
    /// … and its NRMSD at most this (the paper's acceptance bars, SPEC §10).
    pub max_nrmsd: f64,
}

impl Default for FitParams {
    fn default() -> Self {
        FitParams {
            min_width: 1.0,
            max_width: 25.0,
            initial_temperature: 1.0,
            temperature_reduction: 0.85,
            cycles_per_step_adjustment: 20,
            step_adjustments_per_temperature: 5,
            tolerance: 1e-8,
            tolerance_temperatures: 4,
            max_evaluations: 200_000,
            seed: 20130919,
            chains: 4,
            polish: NelderMeadParams::default(),
            min_r2: R2_ACCEPTABLE,
            max_nrmsd: NRMSD_ACCEPTABLE,
        }
    }
}

/// Validated [`FitParams`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "FitParams", into = "FitParams"))]
pub struct FitSettings {
    params: FitParams,
    polish: NelderMeadSettings,
}

impl TryFrom<FitParams> for FitSettings {
    type Error = PrimitivesError;
    fn try_from(params: FitParams) -> Result<Self> {
        params.check()
    }
}

impl From<FitSettings> for FitParams {
    fn from(settings: FitSettings) -> Self {
        settings.params
    }
}

impl Default for FitSettings {
    fn default() -> Self {
        FitParams::default()
            .check()
            .expect("the default fit settings are valid")
    }
}

impl FitParams {
    /// Checks every setting; the annealer's and the polish's are checked by their own rules.
    pub fn check(self) -> Result<FitSettings> {
        if !(self.min_width.is_finite() && self.min_width > 0.0) {
            return Err(PrimitivesError::invalid(
                "min_width",
                self.min_width,
                "must be positive (% of stance)",
            ));
        }
        if !(self.max_width.is_finite() && self.max_width > self.min_width) {
            return Err(PrimitivesError::invalid(
                "max_width",
                self.max_width,
                format!("must be above min_width = {}", self.min_width),
            ));
        }
        if !(0.0..=1.0).contains(&self.min_r2) {
            return Err(PrimitivesError::invalid(
                "min_r2",
                self.min_r2,
                "must be in [0, 1]",
            ));
        }
        if self.chains == 0 {
            return Err(PrimitivesError::invalid(
                "chains",
                0,
                "at least one chain is needed",
            ));
        }
        if !(self.max_nrmsd.is_finite() && self.max_nrmsd > 0.0) {
            return Err(PrimitivesError::invalid(
                "max_nrmsd",
                self.max_nrmsd,
                "must be positive",
            ));
        }
        // The annealer's own rules, on a unit peak.
        self.anneal_params(1.0).check()?;
        let polish = self.polish.clone().check()?;
        Ok(FitSettings {
            params: self,
            polish,
        })
    }

    fn anneal_params(&self, peak: f64) -> AnnealParams {
        AnnealParams {
            initial_temperature: self.initial_temperature * peak,
            temperature_reduction: self.temperature_reduction,
            cycles_per_step_adjustment: self.cycles_per_step_adjustment,
            step_adjustments_per_temperature: self.step_adjustments_per_temperature,
            step_adjustment_factor: 2.0,
            tolerance: self.tolerance * peak,
            tolerance_temperatures: self.tolerance_temperatures,
            max_evaluations: self.max_evaluations,
            initial_steps: InitialSteps::FractionOfRange(0.5),
        }
    }
}

impl FitSettings {
    /// The checked values.
    pub fn params(&self) -> &FitParams {
        &self.params
    }
}

/// A fit of one or two impulses, with its quality against the factor.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FitQuality {
    /// Root-mean-square difference.
    pub rmse: f64,
    /// R² (square of Pearson's r).
    pub r2: f64,
    /// NRMSD (SPEC §10).
    pub nrmsd: f64,
    /// Calls of the objective (annealer and polish).
    pub evaluations: u64,
}

/// The best single Gaussian.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GaussianFit {
    /// Its parameters.
    pub gaussian: Gaussian,
    /// Its quality.
    pub quality: FitQuality,
}

/// The best sum of two Gaussians.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TwoGaussianFit {
    /// Its parameters.
    pub gaussians: TwoGaussians,
    /// Its quality.
    pub quality: FitQuality,
}

/// Everything known about how well impulses describe one factor.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FactorFit {
    /// The factor's name.
    pub name: String,
    /// The single-Gaussian fit (the paper's XP).
    pub single: GaussianFit,
    /// True when the single Gaussian meets the bars ([`FitParams::min_r2`], `max_nrmsd`).
    pub single_impulse: bool,
    /// When it does not: the two-Gaussian fit, and what the factor looks like.
    pub two: Option<TwoGaussianFit>,
    /// A description of the shape when one impulse does not describe it, e.g. "bursts at
    /// both ends of stance (2 % and 97 %)".
    pub pattern: Option<String>,
}

/// RMSE of `clamp(Σ h_k·e_k(t) − s, 0, 1)` against the target, with the bells `e_k` of the
/// current point cached, so that a move of `h_k` or `s` costs no exponential and a move of
/// `b_k` or `c_k` recomputes only impulse `k`. Coordinates: `[h₁, b₁, c₁, …, h_m, b_m, c_m, s]`.
struct ImpulseSum<'a> {
    t: &'a [f64],
    y: &'a [f64],
    impulses: usize,
    bells: Vec<Vec<f64>>,
    scratch: Vec<f64>,
}

impl<'a> ImpulseSum<'a> {
    fn new(t: &'a [f64], y: &'a [f64], impulses: usize) -> Self {
        ImpulseSum {
            t,
            y,
            impulses,
            bells: vec![vec![0.0; t.len()]; impulses],
            scratch: vec![0.0; t.len()],
        }
    }

    fn bell_into(out: &mut [f64], t: &[f64], b: f64, c: f64) {
        for (o, &ti) in out.iter_mut().zip(t) {
            *o = bell(ti, b, c);
        }
    }

    fn refresh(&mut self, x: &[f64]) {
        for k in 0..self.impulses {
            Self::bell_into(&mut self.bells[k], self.t, x[3 * k + 1], x[3 * k + 2]);
        }
    }

    /// The RMSE with impulse `replaced` (if any) taken from the scratch bell.
    fn rmse_with(&self, x: &[f64], replaced: Option<usize>) -> f64 {
        let s = x[3 * self.impulses];
        let mut sse = 0.0;
        for (p, &target) in self.y.iter().enumerate() {
            let mut g = 0.0;
            for k in 0..self.impulses {
                let e = if replaced == Some(k) {
                    self.scratch[p]
                } else {
                    self.bells[k][p]
                };
                g += x[3 * k] * e;
            }
            let r = (g - s).clamp(0.0, 1.0) - target;
            sse += r * r;
        }
        (sse / self.y.len() as f64).sqrt()
    }
}

impl Objective for ImpulseSum<'_> {
    fn evaluate(&mut self, x: &[f64], changed: Option<usize>) -> f64 {
        match changed {
            Some(i) if i < 3 * self.impulses && i % 3 != 0 => {
                let k = i / 3;
                Self::bell_into(&mut self.scratch, self.t, x[3 * k + 1], x[3 * k + 2]);
                self.rmse_with(x, Some(k))
            }
            Some(_) => self.rmse_with(x, None),
            None => {
                // Any point: no cached bell can be trusted. Evaluate from scratch, leaving the
                // cache (the annealer's current point) untouched.
                let s = x[3 * self.impulses];
                let mut sse = 0.0;
                for (&ti, &target) in self.t.iter().zip(self.y) {
                    let mut g = 0.0;
                    for k in 0..self.impulses {
                        g += x[3 * k] * bell(ti, x[3 * k + 1], x[3 * k + 2]);
                    }
                    let r = (g - s).clamp(0.0, 1.0) - target;
                    sse += r * r;
                }
                (sse / self.y.len() as f64).sqrt()
            }
        }
    }

    fn accepted(&mut self, x: &[f64], changed: Option<usize>) {
        match changed {
            Some(i) if i < 3 * self.impulses && i % 3 != 0 => {
                std::mem::swap(&mut self.bells[i / 3], &mut self.scratch);
            }
            Some(_) => {}
            None => self.refresh(x),
        }
    }

    fn restarted(&mut self, x: &[f64]) {
        self.refresh(x);
    }
}

/// The target curve's largest value, checked.
fn peak_of(name: &str, percent: &[f64], curve: &[f64]) -> Result<f64> {
    if percent.len() != curve.len() {
        return Err(impulso_core::Error::LengthMismatch {
            what: format!("factor '{name}'"),
            expected: percent.len(),
            found: curve.len(),
        }
        .into());
    }
    if curve.len() < 5 {
        return Err(impulso_core::Error::TooShort {
            what: format!("fitting factor '{name}'"),
            needed: 5,
            got: curve.len(),
        }
        .into());
    }
    impulso_core::error::ensure_finite(&format!("factor '{name}'"), curve)?;
    impulso_core::error::ensure_finite("percent of stance", percent)?;
    let max = curve.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = curve.iter().copied().fold(f64::INFINITY, f64::min);
    if max - min <= 1e-12 * max.abs().max(1.0) || max <= 0.0 {
        return Err(PrimitivesError::FlatFactor {
            factor: name.to_string(),
            max,
        });
    }
    Ok(max)
}

/// Anneals then polishes `impulses` impulses over `percent`; returns the best point and the
/// number of evaluations.
fn fit_impulses(
    percent: &[f64],
    curve: &[f64],
    peak: f64,
    start: &[f64],
    settings: &FitSettings,
) -> Result<(Vec<f64>, u64)> {
    let p = settings.params();
    let impulses = (start.len() - 1) / 3;
    let (t_min, t_max) = (percent[0], percent[percent.len() - 1]);
    let mut lower = Vec::with_capacity(start.len());
    let mut upper = Vec::with_capacity(start.len());
    for _ in 0..impulses {
        lower.extend([0.0, t_min, p.min_width]);
        upper.extend([2.0 * peak, t_max, p.max_width]);
    }
    lower.push(-peak);
    upper.push(peak);
    let bounds = Bounds::new(lower, upper)?;
    let mut start = start.to_vec();
    bounds.clamp_into(&mut start);
    let anneal = p.anneal_params(peak).check()?;
    let mut objective = ImpulseSum::new(percent, curve, impulses);
    let mut evaluations = 0;
    let mut best: Option<(Vec<f64>, f64)> = None;
    for chain in 0..u64::from(p.chains) {
        let mut annealer = Annealer::chain(&anneal, bounds.clone(), &start, p.seed, chain)?;
        let outcome = annealer.run(&mut objective, &mut Control::new())?;
        evaluations += outcome.evaluations;
        if best
            .as_ref()
            .is_none_or(|(_, value)| outcome.best_value < *value)
        {
            best = Some((outcome.best, outcome.best_value));
        }
    }
    let (annealed, annealed_value) = best.expect("at least one chain ran");
    let polished = nelder_mead(&mut objective, &bounds, &annealed, &settings.polish)?;
    evaluations += polished.evaluations;
    let best = if polished.best_value <= annealed_value {
        polished.best
    } else {
        annealed
    };
    Ok((best, evaluations))
}

fn quality(curve: &[f64], fitted: &[f64], evaluations: u64) -> Result<FitQuality> {
    let agreement = Agreement::between(fitted, curve)?;
    Ok(FitQuality {
        rmse: rmse(fitted, curve)?,
        r2: agreement.r2,
        nrmsd: agreement.nrmsd,
        evaluations,
    })
}

fn clamped(f: impl Fn(f64) -> f64, percent: &[f64]) -> Vec<f64> {
    percent.iter().map(|&t| f(t).clamp(0.0, 1.0)).collect()
}

/// Fits Eq. 1 to `curve` (sampled at `percent`, % of stance) by minimum RMSE.
///
/// ```
/// use impulso_primitives::{FitSettings, Gaussian, fit_gaussian};
/// let percent: Vec<f64> = (0..=100).map(f64::from).collect();
/// let truth = Gaussian { h: 0.6, b: 35.0, c: 8.0, s: 0.02 };
/// let curve: Vec<f64> = percent.iter().map(|&t| truth.value(t).max(0.0)).collect();
/// let fit = fit_gaussian("factor1", &percent, &curve, &FitSettings::default()).unwrap();
/// assert!((fit.gaussian.b - 35.0).abs() < 1e-3 && fit.quality.r2 > 0.9999);
/// ```
pub fn fit_gaussian(
    name: &str,
    percent: &[f64],
    curve: &[f64],
    settings: &FitSettings,
) -> Result<GaussianFit> {
    let peak = peak_of(name, percent, curve)?;
    let min = curve.iter().copied().fold(f64::INFINITY, f64::min);
    let at_peak = percent[curve.iter().position(|&v| v == peak).unwrap_or(0)];
    let start = [peak - min, at_peak, 10.0, -min];
    let (x, evaluations) = fit_impulses(percent, curve, peak, &start, settings)?;
    let gaussian = Gaussian {
        h: x[0],
        b: x[1],
        c: x[2],
        s: x[3],
    };
    let fitted = clamped(|t| gaussian.value(t), percent);
    Ok(GaussianFit {
        gaussian,
        quality: quality(curve, &fitted, evaluations)?,
    })
}

/// Fits a sum of two Gaussians over one baseline to `curve` by minimum RMSE.
pub fn fit_two_gaussians(
    name: &str,
    percent: &[f64],
    curve: &[f64],
    settings: &FitSettings,
) -> Result<TwoGaussianFit> {
    let peak = peak_of(name, percent, curve)?;
    let min = curve.iter().copied().fold(f64::INFINITY, f64::min);
    let (t0, t1) = (percent[0], percent[percent.len() - 1]);
    let quarter = |f: f64| t0 + f * (t1 - t0);
    let start = [
        peak - min,
        quarter(0.25),
        10.0,
        peak - min,
        quarter(0.75),
        10.0,
        -min,
    ];
    let (x, evaluations) = fit_impulses(percent, curve, peak, &start, settings)?;
    let (a, b) = (
        Impulse {
            h: x[0],
            b: x[1],
            c: x[2],
        },
        Impulse {
            h: x[3],
            b: x[4],
            c: x[5],
        },
    );
    let (first, second) = if a.b <= b.b { (a, b) } else { (b, a) };
    let gaussians = TwoGaussians {
        first,
        second,
        s: x[6],
    };
    let fitted = clamped(|t| gaussians.value(t), percent);
    Ok(TwoGaussianFit {
        gaussians,
        quality: quality(curve, &fitted, evaluations)?,
    })
}

/// Describes a two-impulse shape in words.
fn describe(two: &TwoGaussians, span: (f64, f64)) -> String {
    let (t0, t1) = span;
    let edge = 0.2 * (t1 - t0);
    let (a, b) = (two.first.b, two.second.b);
    if a <= t0 + edge && b >= t1 - edge {
        format!("bursts at both ends of stance ({a:.0} % and {b:.0} %)")
    } else {
        format!("two bursts, at {a:.0} % and {b:.0} % of stance")
    }
}

/// Fits one Gaussian to a factor and judges whether it describes it (the paper's bars). When
/// it does not, fits two and says what the factor looks like, instead of passing the poor
/// single fit off as an impulse.
pub fn fit_factor(
    name: &str,
    percent: &[f64],
    curve: &[f64],
    settings: &FitSettings,
) -> Result<FactorFit> {
    let single = fit_gaussian(name, percent, curve, settings)?;
    let p = settings.params();
    let single_impulse = single.quality.r2 >= p.min_r2 && single.quality.nrmsd <= p.max_nrmsd;
    let (two, pattern) = if single_impulse {
        (None, None)
    } else {
        let two = fit_two_gaussians(name, percent, curve, settings)?;
        let span = (percent[0], percent[percent.len() - 1]);
        let pattern = describe(&two.gaussians, span);
        (Some(two), Some(pattern))
    };
    Ok(FactorFit {
        name: name.to_string(),
        single,
        single_impulse,
        two,
        pattern,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis() -> Vec<f64> {
        (0..=100).map(f64::from).collect()
    }

    #[test]
    fn the_cached_objective_agrees_with_a_fresh_evaluation() {
        let t = axis();
        let y: Vec<f64> = t.iter().map(|&v| 0.3 * bell(v, 40.0, 9.0)).collect();
        let mut objective = ImpulseSum::new(&t, &y, 2);
        let mut x = vec![0.2, 30.0, 5.0, 0.1, 70.0, 12.0, -0.01];
        let first = objective.evaluate(&x, None);
        objective.accepted(&x, None);
        for (i, v) in [(1, 42.0), (0, 0.25), (5, 8.0), (6, 0.02), (4, 65.0)] {
            x[i] = v;
            let cached = objective.evaluate(&x, Some(i));
            objective.accepted(&x, Some(i));
            let fresh = objective.evaluate(&x, None);
            assert_eq!(
                cached.to_bits(),
                fresh.to_bits(),
                "after moving coordinate {i}"
            );
        }
        assert_ne!(first, objective.evaluate(&x, None));
    }

    #[test]
    fn flat_and_short_factors_are_errors() {
        let t = axis();
        assert!(matches!(
            fit_gaussian("f", &t, &vec![0.2; 101], &FitSettings::default()),
            Err(PrimitivesError::FlatFactor { .. })
        ));
        assert!(fit_gaussian("f", &t[..3], &[0.0, 1.0, 0.0], &FitSettings::default()).is_err());
        let bad = FitParams {
            max_width: 0.5,
            ..Default::default()
        }
        .check();
        assert!(
            matches!(bad, Err(PrimitivesError::InvalidParameter { name, .. }) if name == "max_width")
        );
        let bad = FitParams {
            temperature_reduction: 2.0,
            ..Default::default()
        }
        .check();
        assert!(bad.is_err());
    }
}
