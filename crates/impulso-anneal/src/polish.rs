//! A local polish: the Nelder–Mead simplex method (Nelder & Mead 1965, with the standard
//! coefficients of Lagarias et al. 1998: reflection 1, expansion 2, contraction ½, shrink ½),
//! kept inside the bounds by projecting every trial point onto the box, as scipy's bounded
//! `minimize(method='Nelder-Mead')` does.
//!
//! It is independent of the annealer: any [`Objective`] and any starting point in the box will
//! do; a typical use polishes the annealer's best point.

use serde::{Deserialize, Serialize};

use crate::bounds::Bounds;
use crate::error::{AnnealError, Result};
use crate::objective::Objective;

/// Settings of [`nelder_mead`], unchecked; [`NelderMeadParams::check`] validates them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NelderMeadParams {
    /// Edge of the starting simplex along each coordinate, as a fraction of its range, in (0, 1].
    pub initial_simplex: f64,
    /// Convergence when every vertex is within this fraction of each coordinate's range of the
    /// best one, ≥ 0 …
    pub x_tolerance: f64,
    /// … and every vertex value within this (absolute) of the best value, ≥ 0.
    pub f_tolerance: f64,
    /// Evaluation budget, ≥ n + 1.
    pub max_evaluations: u64,
    /// Fresh simplices built around the best point after convergence, as long as each one
    /// still improves it by more than `f_tolerance` (a simplex squeezed flat against a bound
    /// can stall short of the minimum; a restart frees it).
    pub restarts: u32,
}

impl Default for NelderMeadParams {
    fn default() -> Self {
        NelderMeadParams {
            initial_simplex: 0.05,
            x_tolerance: 1e-9,
            f_tolerance: 1e-14,
            max_evaluations: 20_000,
            restarts: 3,
        }
    }
}

/// Validated [`NelderMeadParams`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NelderMeadParams", into = "NelderMeadParams")]
pub struct NelderMeadSettings {
    params: NelderMeadParams,
}

impl TryFrom<NelderMeadParams> for NelderMeadSettings {
    type Error = AnnealError;
    fn try_from(params: NelderMeadParams) -> Result<Self> {
        params.check()
    }
}

impl From<NelderMeadSettings> for NelderMeadParams {
    fn from(settings: NelderMeadSettings) -> Self {
        settings.params
    }
}

impl NelderMeadParams {
    /// Checks every setting.
    pub fn check(self) -> Result<NelderMeadSettings> {
        if !(self.initial_simplex > 0.0 && self.initial_simplex <= 1.0) {
            return Err(AnnealError::setting(
                "initial_simplex",
                self.initial_simplex,
                "must be in (0, 1]",
            ));
        }
        for (name, value) in [
            ("x_tolerance", self.x_tolerance),
            ("f_tolerance", self.f_tolerance),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(AnnealError::setting(name, value, "must be finite and >= 0"));
            }
        }
        if self.max_evaluations < 2 {
            return Err(AnnealError::setting(
                "max_evaluations",
                self.max_evaluations,
                "must be at least n + 1 (and at least 2)",
            ));
        }
        Ok(NelderMeadSettings { params: self })
    }
}

impl NelderMeadSettings {
    /// The checked values.
    pub fn params(&self) -> &NelderMeadParams {
        &self.params
    }
}

/// What [`nelder_mead`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolishOutcome {
    /// The best vertex.
    pub best: Vec<f64>,
    /// Its value.
    pub best_value: f64,
    /// Calls of the objective.
    pub evaluations: u64,
    /// True when the tolerances were met, false when the budget ran out first.
    pub converged: bool,
}

struct Counter<'a, O: ?Sized> {
    objective: &'a mut O,
    evaluations: u64,
}

impl<O: Objective + ?Sized> Counter<'_, O> {
    fn eval(&mut self, x: &[f64]) -> Result<f64> {
        let value = self.objective.evaluate(x, None);
        self.evaluations += 1;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(AnnealError::NonFiniteObjective {
                value,
                evaluation: self.evaluations,
                changed: None,
            })
        }
    }
}

/// `out = bounds-projection of (1 + t)·centroid − t·worst`.
fn along(out: &mut [f64], centroid: &[f64], worst: &[f64], t: f64, bounds: &Bounds) {
    for ((o, c), w) in out.iter_mut().zip(centroid).zip(worst) {
        *o = (1.0 + t) * c - t * w;
    }
    bounds.clamp_into(out);
}

/// Minimises `objective` from `start` by the Nelder–Mead method inside `bounds`. Every point
/// evaluated lies in the box. The objective is always told `changed = None`.
///
/// ```
/// use impulso_anneal::{Bounds, FnObjective, NelderMeadParams, nelder_mead};
/// let bounds = Bounds::new(vec![-5.0; 2], vec![5.0; 2]).unwrap();
/// let mut f = FnObjective(|x: &[f64]| (x[0] - 1.0).powi(2) + 10.0 * (x[1] + 2.0).powi(2));
/// let out = nelder_mead(&mut f, &bounds, &[0.0, 0.0], &NelderMeadParams::default().check().unwrap()).unwrap();
/// assert!((out.best[0] - 1.0).abs() < 1e-6 && (out.best[1] + 2.0).abs() < 1e-6);
/// ```
pub fn nelder_mead<O: Objective + ?Sized>(
    objective: &mut O,
    bounds: &Bounds,
    start: &[f64],
    settings: &NelderMeadSettings,
) -> Result<PolishOutcome> {
    bounds.check_point(start)?;
    let p = settings.params();
    let mut counter = Counter {
        objective,
        evaluations: 0,
    };
    let mut best = start.to_vec();
    let mut best_value = counter.eval(start)?;
    let mut converged = false;
    for attempt in 0..=p.restarts {
        let (value, round_converged) =
            simplex_search(&mut counter, bounds, &mut best, best_value, p)?;
        let improvement = best_value - value;
        best_value = value;
        converged = round_converged;
        if !converged || (attempt > 0 && improvement <= p.f_tolerance) {
            break;
        }
    }
    Ok(PolishOutcome {
        best,
        best_value,
        evaluations: counter.evaluations,
        converged,
    })
}

/// One Nelder–Mead search from `best` (value `best_value`); leaves the best vertex in `best`
/// and returns its value and whether the tolerances were met.
fn simplex_search<O: Objective + ?Sized>(
    counter: &mut Counter<'_, O>,
    bounds: &Bounds,
    best: &mut [f64],
    best_value: f64,
    p: &NelderMeadParams,
) -> Result<(f64, bool)> {
    let n = bounds.len();
    // The starting simplex: `best` and one vertex moved along each coordinate (inwards when
    // the move would leave the box).
    let mut vertices: Vec<(f64, Vec<f64>)> = Vec::with_capacity(n + 1);
    vertices.push((best_value, best.to_vec()));
    for k in 0..n {
        if counter.evaluations >= p.max_evaluations {
            return Ok((best_value, false));
        }
        let mut v = best.to_vec();
        let delta = p.initial_simplex * bounds.range(k);
        v[k] = if v[k] + delta <= bounds.upper()[k] {
            v[k] + delta
        } else {
            v[k] - delta
        };
        bounds.clamp_into(&mut v);
        vertices.push((counter.eval(&v)?, v));
    }
    let order = |vertices: &mut Vec<(f64, Vec<f64>)>| {
        vertices.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    };
    order(&mut vertices);
    let mut centroid = vec![0.0; n];
    let mut reflected = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut converged = false;
    while counter.evaluations < p.max_evaluations {
        let (best_value, best) = (&vertices[0].0, &vertices[0].1);
        let x_spread = vertices[1..].iter().all(|(_, v)| {
            v.iter()
                .zip(best)
                .enumerate()
                .all(|(i, (a, b))| (a - b).abs() <= p.x_tolerance * bounds.range(i))
        });
        let f_spread = vertices[1..]
            .iter()
            .all(|(f, _)| (f - best_value).abs() <= p.f_tolerance);
        if x_spread && f_spread {
            converged = true;
            break;
        }
        centroid.iter_mut().for_each(|c| *c = 0.0);
        for (_, v) in &vertices[..n] {
            for (c, x) in centroid.iter_mut().zip(v) {
                *c += x / n as f64;
            }
        }
        let worst_value = vertices[n].0;
        let second_worst = vertices[n - 1].0;
        along(&mut reflected, &centroid, &vertices[n].1, 1.0, bounds);
        let f_reflected = counter.eval(&reflected)?;
        let mut shrink = false;
        if f_reflected < vertices[0].0 {
            along(&mut trial, &centroid, &vertices[n].1, 2.0, bounds);
            let f_expanded = counter.eval(&trial)?;
            if f_expanded < f_reflected {
                replace_worst(&mut vertices, &trial, f_expanded);
            } else {
                replace_worst(&mut vertices, &reflected, f_reflected);
            }
        } else if f_reflected < second_worst {
            replace_worst(&mut vertices, &reflected, f_reflected);
        } else if f_reflected < worst_value {
            // Outside contraction.
            along(&mut trial, &centroid, &vertices[n].1, 0.5, bounds);
            let f_contracted = counter.eval(&trial)?;
            if f_contracted <= f_reflected {
                replace_worst(&mut vertices, &trial, f_contracted);
            } else {
                shrink = true;
            }
        } else {
            // Inside contraction.
            along(&mut trial, &centroid, &vertices[n].1, -0.5, bounds);
            let f_contracted = counter.eval(&trial)?;
            if f_contracted < worst_value {
                replace_worst(&mut vertices, &trial, f_contracted);
            } else {
                shrink = true;
            }
        }
        if shrink {
            let (head, tail) = vertices.split_at_mut(1);
            let best = &head[0].1;
            for (value, v) in tail.iter_mut() {
                for (x, b) in v.iter_mut().zip(best) {
                    *x = b + 0.5 * (*x - b);
                }
                *value = counter.eval(v)?;
            }
        }
        order(&mut vertices);
    }
    best.copy_from_slice(&vertices[0].1);
    Ok((vertices[0].0, converged))
}

fn replace_worst(vertices: &mut [(f64, Vec<f64>)], point: &[f64], value: f64) {
    let worst = vertices
        .last_mut()
        .expect("a simplex has n + 1 >= 2 vertices");
    worst.1.copy_from_slice(point);
    worst.0 = value;
}
