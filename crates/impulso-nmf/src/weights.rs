//! From weights to modules (Sartori et al. 2013, Methods and Table 1, Table A1; SPEC §4).
//!
//! * Normalised weights: `W̄_j,i = W_j,i / max_j W_j,i`, per muscle group i, so that each group's
//!   largest weight is 1.
//! * Weights accounting for the factor's peak (Table A1, right half): the weights multiplied by
//!   the peak of their factor, `W_j,i·max_t H_j(t)`, then normalised per group as above. Unlike
//!   `W̄` this does not depend on how the scale is shared between W and H. The paper does not
//!   say which peak it took; [`peak_scaled_weights`] uses the factors' own peaks (the peaks of
//!   the averaged or fitted primitives can be passed to [`scaled_by`] instead).
//! * A group belongs to factor j when `W̄_j,i ≥ 0.4` (the paper's cut-off, after Neptune et al.
//!   2009); a group with several such factors is excited by their average. Groups with the same
//!   set of factors form a module (Table 1: "Module 6 using (XP1+XP5)/2: hip adductors,
//!   gracilis").
//! * A factor is labelled by its dominant groups: those whose largest weight it carries.
//!
//! ```
//! use impulso_nmf::weights::{Modules, normalised};
//! let w = vec![vec![2.0, 0.2], vec![0.1, 1.0], vec![0.9, 1.5]];
//! let bar = normalised(&w);
//! assert_eq!(bar[2], vec![0.6, 1.0]);
//! let groups = ["ham".to_string(), "ta".into(), "add".into()];
//! let modules = Modules::assign(&bar, &groups, 0.4).unwrap();
//! assert_eq!(modules.modules.len(), 3); // {ham}: XP1, {ta}: XP2, {add}: (XP1+XP2)/2
//! assert_eq!(modules.modules[2].excitation(), "(XP1+XP2)/2");
//! ```

use crate::error::{NmfError, Result};
use crate::factorise::Factorisation;

/// The paper's cut-off on normalised weights.
pub const CUT_OFF: f64 = 0.4;

/// `W̄`: each row (muscle group) divided by its largest weight; an all-zero row stays zero.
pub fn normalised(weights: &[Vec<f64>]) -> Vec<Vec<f64>> {
    weights
        .iter()
        .map(|row| {
            let top = row.iter().fold(0.0f64, |a, &b| a.max(b));
            row.iter()
                .map(|w| if top > 0.0 { w / top } else { 0.0 })
                .collect()
        })
        .collect()
}

/// Each factor's weights multiplied by `peaks[j]`, then normalised per group.
pub fn scaled_by(weights: &[Vec<f64>], peaks: &[f64]) -> Vec<Vec<f64>> {
    let scaled: Vec<Vec<f64>> = weights
        .iter()
        .map(|row| row.iter().zip(peaks).map(|(w, p)| w * p).collect())
        .collect();
    normalised(&scaled)
}

/// The weights accounting for each factor's peak (Table A1, right half).
pub fn peak_scaled_weights(factorisation: &Factorisation) -> Vec<Vec<f64>> {
    scaled_by(&factorisation.weights(), &factorisation.activation_peaks())
}

/// Groups excited by the same set of factors.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Module {
    /// The factors (0-based), increasing; the module's excitation is their average.
    pub factors: Vec<usize>,
    /// The muscle groups (0-based rows of W), in row order.
    pub groups: Vec<usize>,
}

impl Module {
    /// The excitation in the paper's notation: `XP3` or `(XP1+XP5)/2` (factors 1-based).
    pub fn excitation(&self) -> String {
        let names: Vec<String> = self
            .factors
            .iter()
            .map(|j| format!("XP{}", j + 1))
            .collect();
        match names.len() {
            0 => "none".into(),
            1 => names[0].clone(),
            n => format!("({})/{n}", names.join("+")),
        }
    }
}

/// The assignment of groups to factors and the modules it yields.
#[derive(Debug, Clone, PartialEq)]
pub struct Modules {
    /// The names of the groups.
    pub groups: Vec<String>,
    /// The cut-off used.
    pub cut_off: f64,
    /// For each group, the factors with normalised weight ≥ the cut-off.
    pub assignment: Vec<Vec<usize>>,
    /// Single-factor modules first (by factor), then the shared ones (by number of factors,
    /// then by factors).
    pub modules: Vec<Module>,
}

impl Modules {
    /// Assigns each group to the factors where its normalised weight reaches `cut_off`.
    pub fn assign(normalised: &[Vec<f64>], groups: &[String], cut_off: f64) -> Result<Self> {
        if !(cut_off.is_finite() && cut_off > 0.0 && cut_off <= 1.0) {
            return Err(NmfError::invalid("cut_off", cut_off, "must be in (0, 1]"));
        }
        if normalised.len() != groups.len() {
            return Err(NmfError::Shape {
                what: "normalised weights".into(),
                expected: format!("{} rows (one per group)", groups.len()),
                found: normalised.len().to_string(),
            });
        }
        let assignment: Vec<Vec<usize>> = normalised
            .iter()
            .map(|row| (0..row.len()).filter(|&j| row[j] >= cut_off).collect())
            .collect();
        let mut modules: Vec<Module> = Vec::new();
        for (i, factors) in assignment.iter().enumerate() {
            match modules.iter_mut().find(|m| &m.factors == factors) {
                Some(m) => m.groups.push(i),
                None => modules.push(Module {
                    factors: factors.clone(),
                    groups: vec![i],
                }),
            }
        }
        // Single factors first, then shared ones, then groups with no factor at all.
        modules.sort_by_key(|m| {
            let size = if m.factors.is_empty() {
                usize::MAX
            } else {
                m.factors.len()
            };
            (size, m.factors.clone())
        });
        Ok(Modules {
            groups: groups.to_vec(),
            cut_off,
            assignment,
            modules,
        })
    }

    /// The listing in the format of the paper's Table 1, one module per line:
    /// `Module 6 using (XP1+XP5)/2: add_long_r, gra_r`.
    pub fn table(&self) -> String {
        let mut out = String::new();
        for (index, module) in self.modules.iter().enumerate() {
            let names: Vec<&str> = module
                .groups
                .iter()
                .map(|&i| self.groups[i].as_str())
                .collect();
            out.push_str(&format!(
                "Module {} using {}: {}\n",
                index + 1,
                module.excitation(),
                names.join(", ")
            ));
        }
        out
    }
}

/// For each factor, its dominant groups (those whose largest normalised weight, 1, is on
/// it), by decreasing raw weight; a factor that dominates no group is labelled by the group
/// with its largest normalised weight.
pub fn dominant_groups(weights: &[Vec<f64>]) -> Vec<Vec<usize>> {
    let bar = normalised(weights);
    let k = weights.first().map_or(0, Vec::len);
    (0..k)
        .map(|j| {
            let mut dominant: Vec<usize> = (0..weights.len())
                .filter(|&i| bar[i][j] >= 1.0 && weights[i][j] > 0.0)
                .collect();
            if dominant.is_empty() {
                let best = (0..weights.len()).fold(None, |best: Option<usize>, i| match best {
                    Some(b) if bar[b][j] >= bar[i][j] => Some(b),
                    _ => Some(i),
                });
                dominant.extend(best);
            }
            dominant.sort_by(|&a, &b| weights[b][j].total_cmp(&weights[a][j]).then(a.cmp(&b)));
            dominant
        })
        .collect()
}

/// Labels `XPj: group/group/…` from [`dominant_groups`].
pub fn factor_labels(weights: &[Vec<f64>], groups: &[String]) -> Vec<String> {
    dominant_groups(weights)
        .iter()
        .map(|d| {
            d.iter()
                .map(|&i| groups[i].as_str())
                .collect::<Vec<_>>()
                .join("/")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The left half of the paper's Table A1 (normalised weights, XP1..XP5).
    fn table_a1() -> (Vec<String>, Vec<Vec<f64>>) {
        let rows: [(&str, [f64; 5]); 16] = [
            ("medham", [1.00, 0.00, 0.35, 0.00, 0.00]),
            ("latham", [1.00, 0.03, 0.01, 0.10, 0.00]),
            ("recfem", [0.00, 1.00, 0.29, 0.00, 0.00]),
            ("sar", [0.00, 1.00, 0.00, 0.02, 0.10]),
            ("vaslat", [0.01, 0.27, 1.00, 0.03, 0.00]),
            ("vasmed", [0.00, 0.26, 1.00, 0.13, 0.00]),
            ("gmax", [0.18, 0.00, 1.00, 0.14, 0.27]),
            ("gmed", [0.00, 0.00, 1.00, 0.05, 0.37]),
            ("gaslat", [0.00, 0.06, 0.02, 1.00, 0.00]),
            ("gasmed", [0.18, 0.00, 0.00, 1.00, 0.00]),
            ("per", [0.09, 0.00, 0.23, 1.00, 0.00]),
            ("sol", [0.00, 0.01, 0.16, 1.00, 0.00]),
            ("tibant", [0.02, 0.00, 0.00, 0.13, 1.00]),
            ("add", [0.77, 0.32, 0.00, 0.09, 1.00]),
            ("gra", [0.63, 0.26, 0.35, 0.00, 1.00]),
            ("tfl", [0.00, 1.00, 0.92, 0.54, 0.16]),
        ];
        (
            rows.iter().map(|r| r.0.to_string()).collect(),
            rows.iter().map(|r| r.1.to_vec()).collect(),
        )
    }

    #[test]
    fn the_papers_weights_give_the_papers_seven_modules() {
        let (groups, w) = table_a1();
        let modules = Modules::assign(&normalised(&w), &groups, CUT_OFF).unwrap();
        let expected = "\
Module 1 using XP1: medham, latham
Module 2 using XP2: recfem, sar
Module 3 using XP3: vaslat, vasmed, gmax, gmed
Module 4 using XP4: gaslat, gasmed, per, sol
Module 5 using XP5: tibant
Module 6 using (XP1+XP5)/2: add, gra
Module 7 using (XP2+XP3+XP4)/3: tfl
";
        assert_eq!(modules.table(), expected);
        let labels = factor_labels(&w, &groups);
        assert_eq!(labels[0], "medham/latham");
        assert!(
            labels[4].contains("tibant") && labels[4].contains("add"),
            "{}",
            labels[4]
        );
    }

    #[test]
    fn peak_scaling_is_the_papers_right_half_in_form() {
        // tfl with peaks chosen so that XP3 overtakes XP2 (as in Table A1).
        let w = vec![vec![0.0, 1.0, 0.92, 0.54, 0.16]];
        let scaled = scaled_by(&w, &[1.0, 0.68, 1.0, 0.70, 1.09]);
        assert_eq!(scaled[0][2], 1.0);
        assert!((scaled[0][1] - 0.74).abs() < 0.01, "{:?}", scaled[0]);
        assert!((scaled[0][3] - 0.41).abs() < 0.01, "{:?}", scaled[0]);
    }

    #[test]
    fn zero_rows_and_bad_cut_off() {
        assert_eq!(normalised(&[vec![0.0, 0.0]]), vec![vec![0.0, 0.0]]);
        let g = ["a".to_string()];
        assert!(Modules::assign(&[vec![1.0]], &g, 0.0).is_err());
        assert!(Modules::assign(&[vec![1.0]], &g, 1.5).is_err());
        let m = Modules::assign(&[vec![0.0]], &g, 0.4).unwrap();
        assert_eq!(m.modules[0].excitation(), "none");
    }
}
