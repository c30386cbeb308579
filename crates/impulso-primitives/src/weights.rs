//! NMF weights `W` (muscle groups × factors), their normalisation (SPEC §4: `W̄_j,i = W_j,i /
//! max_j W_j,i` per group), and the labelling of factors as the paper's XPs by their dominant
//! muscles.

use crate::anatomy::{Anatomy, ChannelTarget};
use crate::error::{PrimitivesError, Result};
use impulso_core::MtuSet;

/// The paper's cut-off: a group belongs to XP `j` when `W̄_j,i ≥ 0.4` (Neptune et al. 2009).
pub const MODULE_CUTOFF: f64 = 0.4;

/// Raw NMF weights: `values[i][j]` is the weight of factor `j` on group (EMG channel) `i`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Weights {
    groups: Vec<String>,
    factors: Vec<String>,
    values: Vec<Vec<f64>>,
}

impl Weights {
    /// Checked weights: one row per group, one value per factor, all finite and ≥ 0.
    pub fn new(groups: Vec<String>, factors: Vec<String>, values: Vec<Vec<f64>>) -> Result<Self> {
        if groups.len() != values.len() || groups.is_empty() || factors.is_empty() {
            return Err(PrimitivesError::Weights(format!(
                "{} groups, {} rows, {} factors",
                groups.len(),
                values.len(),
                factors.len()
            )));
        }
        for (group, row) in groups.iter().zip(&values) {
            if row.len() != factors.len() {
                return Err(PrimitivesError::Weights(format!(
                    "group '{group}' has {} weights for {} factors",
                    row.len(),
                    factors.len()
                )));
            }
            if let Some(v) = row.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(PrimitivesError::Weights(format!(
                    "group '{group}' has the weight {v}; weights are finite and >= 0"
                )));
            }
        }
        Ok(Weights {
            groups,
            factors,
            values,
        })
    }

    /// Group (channel) names.
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    /// Factor names.
    pub fn factors(&self) -> &[String] {
        &self.factors
    }

    /// The raw weights, `[group][factor]`.
    pub fn values(&self) -> &[Vec<f64>] {
        &self.values
    }

    /// `W̄`: each group's weights over their largest (a group with all weights 0 stays 0).
    pub fn normalised(&self) -> Vec<Vec<f64>> {
        self.values
            .iter()
            .map(|row| {
                let max = row.iter().copied().fold(0.0, f64::max);
                row.iter()
                    .map(|v| if max > 0.0 { v / max } else { 0.0 })
                    .collect()
            })
            .collect()
    }

    /// Each factor's weights over their largest: which groups dominate it.
    pub fn by_factor(&self) -> Vec<Vec<f64>> {
        let scales = self.unit_peak_scales();
        self.values
            .iter()
            .map(|row| {
                row.iter()
                    .zip(&scales)
                    .map(|(v, s)| if *s > 0.0 { v / s } else { 0.0 })
                    .collect()
            })
            .collect()
    }

    /// The largest weight of each factor. NMF leaves the scale between `W` and `H` free;
    /// dividing `W`'s columns by these and multiplying `H`'s rows by them
    /// ([`crate::Factorisation::rescale`]) leaves `W·H` unchanged and puts `H` in the units of
    /// the envelopes (the factor is the excitation of its most weighted group).
    pub fn unit_peak_scales(&self) -> Vec<f64> {
        (0..self.factors.len())
            .map(|j| self.values.iter().map(|row| row[j]).fold(0.0, f64::max))
            .collect()
    }

    /// Divides factor `j`'s weights by `scale[j]`.
    pub fn rescale(&mut self, scale: &[f64]) -> Result<()> {
        if scale.len() != self.factors.len() || scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(PrimitivesError::Weights(
                "one positive, finite scale per factor is needed".into(),
            ));
        }
        for row in &mut self.values {
            row.iter_mut().zip(scale).for_each(|(v, s)| *v /= s);
        }
        Ok(())
    }

    /// For each group, the factors with `W̄ ≥ cutoff` (indices), in factor order.
    pub fn modules(&self, cutoff: f64) -> Vec<Vec<usize>> {
        self.normalised()
            .iter()
            .map(|row| {
                let any = row.iter().any(|v| *v > 0.0);
                (0..row.len())
                    .filter(|&j| any && row[j] >= cutoff)
                    .collect()
            })
            .collect()
    }
}

/// Which factor stands for one of the paper's XPs.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct XpMatch {
    /// The XP (`XP1` … `XP5`).
    pub xp: String,
    /// The paper's groups defining it that were recorded (channel names).
    pub channels: Vec<String>,
    /// The factor that stands for it (index), or `None` when none of its groups was recorded.
    pub factor: Option<usize>,
    /// Mean by-factor weight of those channels on the factor (1: they are its dominant muscles).
    pub score: f64,
}

/// What dominates one factor, and which XPs it stands for.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FactorLabel {
    /// The factor's name.
    pub factor: String,
    /// Channels with a by-factor weight of at least 0.4, largest first.
    pub dominant: Vec<(String, f64)>,
    /// The XPs it stands for (may be none, or several).
    pub xps: Vec<String>,
}

/// The factors labelled as the paper's XPs.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Labelling {
    /// One entry per XP of Table 1.
    pub xps: Vec<XpMatch>,
    /// One entry per factor.
    pub factors: Vec<FactorLabel>,
}

impl Labelling {
    /// The factor (index) standing for `xp`.
    pub fn factor_of(&self, xp: &str) -> Option<usize> {
        self.xps.iter().find(|m| m.xp == xp).and_then(|m| m.factor)
    }
}

/// Labels the factors by their dominant muscles: each XP of the paper goes to the factor on
/// which its defining groups ([`Anatomy::signature`]) weigh most (mean by-factor weight). A
/// factor may stand for several XPs (when the recorded channels do not separate them) or
/// none.
pub fn label_factors(weights: &Weights, anatomy: &Anatomy, mtus: &MtuSet) -> Labelling {
    let by_factor = weights.by_factor();
    let targets: Vec<Option<ChannelTarget>> = weights
        .groups()
        .iter()
        .map(|c| anatomy.channel_target(c, mtus))
        .collect();
    let mut xps = Vec::new();
    for xp in anatomy.table1_xps() {
        let signature = anatomy.signature(&xp);
        let rows: Vec<usize> = (0..weights.groups().len())
            .filter(
                |&i| matches!(targets[i], Some(ChannelTarget::Group(g)) if signature.contains(&g)),
            )
            .collect();
        let mut best: (Option<usize>, f64) = (None, 0.0);
        if !rows.is_empty() {
            let scores = (0..weights.factors().len())
                .map(|j| rows.iter().map(|&i| by_factor[i][j]).sum::<f64>() / rows.len() as f64);
            for (j, score) in scores.enumerate() {
                if best.0.is_none() || score > best.1 {
                    best = (Some(j), score);
                }
            }
        }
        xps.push(XpMatch {
            xp,
            channels: rows.iter().map(|&i| weights.groups()[i].clone()).collect(),
            factor: best.0,
            score: best.1,
        });
    }
    let factors = weights
        .factors()
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let mut dominant: Vec<(String, f64)> = weights
                .groups()
                .iter()
                .zip(&by_factor)
                .filter(|(_, row)| row[j] >= MODULE_CUTOFF)
                .map(|(g, row)| (g.clone(), row[j]))
                .collect();
            dominant.sort_by(|a, b| b.1.total_cmp(&a.1));
            FactorLabel {
                factor: name.clone(),
                dominant,
                xps: xps
                    .iter()
                    .filter(|m| m.factor == Some(j))
                    .map(|m| m.xp.clone())
                    .collect(),
            }
        })
        .collect();
    Labelling { xps, factors }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_and_cutoff() {
        let w = Weights::new(
            vec!["a".into(), "b".into(), "c".into()],
            vec!["f1".into(), "f2".into()],
            vec![vec![2.0, 1.0], vec![0.1, 0.5], vec![0.0, 0.0]],
        )
        .unwrap();
        assert_eq!(
            w.normalised(),
            vec![vec![1.0, 0.5], vec![0.2, 1.0], vec![0.0, 0.0]]
        );
        assert_eq!(w.modules(MODULE_CUTOFF), vec![vec![0, 1], vec![1], vec![]]);
        assert_eq!(w.unit_peak_scales(), vec![2.0, 1.0]);
        assert_eq!(w.by_factor()[1], vec![0.05, 0.5]);
        assert!(Weights::new(vec!["a".into()], vec!["f".into()], vec![vec![-1.0]]).is_err());
    }
}
