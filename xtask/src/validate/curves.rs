//! The per-stance curves the model tests compare: for each task, the experimental moments and,
//! for each model, the predicted moments and activations, every curve time-normalised onto
//! 101 points of a validation stance.

use anyhow::{Context, Result, ensure};
use impulso_core::metrics::Agreement;

use super::ensemble::Ensemble;

/// Named quantities (DOFs or MTUs), each with one curve per stance.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curves {
    /// Quantity names, in order.
    pub names: Vec<String>,
    /// `stances[q][s]`: quantity `q` over stance `s` (101 points).
    pub stances: Vec<Vec<Vec<f64>>>,
}

impl Curves {
    /// Empty curves for these quantities.
    pub fn new(names: Vec<String>) -> Self {
        let n = names.len();
        Curves {
            names,
            stances: vec![Vec::new(); n],
        }
    }

    /// Adds one stance: one curve per quantity, in order.
    pub fn push_stance(&mut self, curves: Vec<Vec<f64>>) -> Result<()> {
        ensure!(
            curves.len() == self.names.len(),
            "{} curves for {} quantities",
            curves.len(),
            self.names.len()
        );
        for (q, c) in self.stances.iter_mut().zip(curves) {
            q.push(c);
        }
        Ok(())
    }

    /// Appends every stance of `other` (same quantities).
    pub fn extend(&mut self, other: &Curves) -> Result<()> {
        ensure!(
            self.names == other.names,
            "pooling curves of different quantities"
        );
        for (q, o) in self.stances.iter_mut().zip(&other.stances) {
            q.extend(o.iter().cloned());
        }
        Ok(())
    }

    /// Index of a quantity.
    pub fn index(&self, name: &str) -> Result<usize> {
        self.names
            .iter()
            .position(|n| n == name)
            .with_context(|| format!("no curves of '{name}'"))
    }

    /// The ensemble (mean ± SD over stances) of quantity `q`.
    pub fn ensemble(&self, q: usize) -> Result<Ensemble> {
        Ensemble::of(&self.stances[q]).with_context(|| format!("ensemble of '{}'", self.names[q]))
    }

    /// Number of stances.
    pub fn n_stances(&self) -> usize {
        self.stances.first().map_or(0, Vec::len)
    }

    /// True when every value is finite.
    pub fn all_finite(&self) -> bool {
        self.stances
            .iter()
            .flatten()
            .flatten()
            .all(|v| v.is_finite())
    }
}

/// One model's predictions on one task.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Predicted {
    /// Joint moments, N·m, per DOF.
    pub moments: Curves,
    /// Activations per MTU.
    pub activations: Curves,
}

/// What the model tests need of one task.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskCurves {
    /// The task.
    pub task: String,
    /// Inverse-dynamics moments, N·m, per DOF.
    pub experimental: Curves,
    /// XP-driven model.
    pub xp: Predicted,
    /// EMG-driven model.
    pub emg: Predicted,
    /// EMG-assisted (hybrid) model: tracks the inverse-dynamics moments frame by frame.
    pub hybrid: Predicted,
}

impl TaskCurves {
    /// Every task's stances together (the paper's "all tasks").
    pub fn pooled(tasks: &[TaskCurves]) -> Result<TaskCurves> {
        let first = tasks.first().context("no tasks to pool")?;
        let mut all = TaskCurves {
            task: "all".into(),
            ..first.clone()
        };
        for t in &tasks[1..] {
            all.experimental.extend(&t.experimental)?;
            all.xp.moments.extend(&t.xp.moments)?;
            all.xp.activations.extend(&t.xp.activations)?;
            all.emg.moments.extend(&t.emg.moments)?;
            all.emg.activations.extend(&t.emg.activations)?;
            all.hybrid.moments.extend(&t.hybrid.moments)?;
            all.hybrid.activations.extend(&t.hybrid.activations)?;
        }
        Ok(all)
    }
}

/// Agreement of two ensemble means, or `None` when one of them is constant (R² undefined).
pub fn agreement_of_means(predicted: &Ensemble, reference: &Ensemble) -> Option<Agreement> {
    Agreement::between(&predicted.mean, &reference.mean).ok()
}

/// "0.81/0.15" as the paper's tables print R²/NRMSD, with `*` when a bar is missed.
pub fn cell(a: Option<Agreement>) -> String {
    match a {
        None => "–".into(),
        Some(a) => format!(
            "{:.2}/{:.2}{}",
            a.r2,
            a.nrmsd,
            if a.acceptable() { "" } else { "*" }
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooling_appends_stances() {
        let mut c = Curves::new(vec!["a".into()]);
        c.push_stance(vec![vec![1.0, 2.0]]).unwrap();
        assert!(c.push_stance(vec![]).is_err());
        let t = TaskCurves {
            task: "x".into(),
            experimental: c.clone(),
            xp: Predicted {
                moments: c.clone(),
                activations: c.clone(),
            },
            emg: Predicted {
                moments: c.clone(),
                activations: c.clone(),
            },
            hybrid: Predicted {
                moments: c.clone(),
                activations: c,
            },
        };
        let all = TaskCurves::pooled(&[t.clone(), t]).unwrap();
        assert_eq!(all.experimental.n_stances(), 2);
        assert_eq!(all.task, "all");
        assert_eq!(cell(None), "–");
        let a = Agreement {
            r2: 0.5,
            nrmsd: 0.1,
        };
        assert_eq!(cell(Some(a)), "0.50/0.10*");
    }
}
