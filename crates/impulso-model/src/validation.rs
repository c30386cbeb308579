//! Predicted against experimental joint moments over stances, as the paper validates them
//! (SPEC §10): each stance time-normalised onto 0–100 % (101 points), then R² and NRMSD.

use impulso_core::normalize::{STANCE_POINTS, time_normalize};
use impulso_core::{Agreement, Stance, TimeSeries};

use crate::{ModelError, Result};

/// How well one DOF's moment agrees with inverse dynamics over the stances of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct DofAgreement {
    /// The DOF.
    pub dof: String,
    /// R² and NRMSD of each stance.
    pub per_stance: Vec<Agreement>,
    /// Their means over the stances.
    pub mean: Agreement,
    /// R² and NRMSD of all stances' normalised curves concatenated.
    pub pooled: Agreement,
}

/// Compares the columns `dofs` of `predicted` and `experimental` (named alike) over every
/// stance that lies within both series. Fails when no stance does, or a column is missing or
/// constant over a stance.
pub fn moment_agreement(
    predicted: &TimeSeries,
    experimental: &TimeSeries,
    dofs: &[String],
    stances: &[Stance],
) -> Result<Vec<DofAgreement>> {
    let within = |s: &TimeSeries, stance: &Stance| {
        s.span()
            .is_some_and(|(a, b)| stance.start >= a && stance.end <= b)
    };
    let used: Vec<Stance> = stances
        .iter()
        .filter(|s| within(predicted, s) && within(experimental, s))
        .copied()
        .collect();
    if used.is_empty() {
        return Err(ModelError::input(
            "moment validation",
            "no stance lies within both the predicted and the experimental moments",
        ));
    }
    dofs.iter()
        .map(|dof| {
            let p = predicted.select(std::slice::from_ref(dof))?;
            let e = experimental.select(std::slice::from_ref(dof))?;
            let mut per_stance = Vec::with_capacity(used.len());
            let (mut all_p, mut all_e) = (Vec::new(), Vec::new());
            for stance in &used {
                let pn = time_normalize(&p, *stance, STANCE_POINTS)?;
                let en = time_normalize(&e, *stance, STANCE_POINTS)?;
                let (pc, ec) = (pn.column_at(0), en.column_at(0));
                per_stance.push(Agreement::between(pc, ec)?);
                all_p.extend_from_slice(pc);
                all_e.extend_from_slice(ec);
            }
            let n = per_stance.len() as f64;
            let mean = Agreement {
                r2: per_stance.iter().map(|a| a.r2).sum::<f64>() / n,
                nrmsd: per_stance.iter().map(|a| a.nrmsd).sum::<f64>() / n,
            };
            Ok(DofAgreement {
                dof: dof.clone(),
                per_stance,
                mean,
                pooled: Agreement::between(&all_p, &all_e)?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scaled_copy_correlates_perfectly_and_no_stance_is_an_error() {
        let t: Vec<f64> = (0..300).map(|i| i as f64 * 0.01).collect();
        let x: Vec<f64> = t.iter().map(|t| (3.0 * t).sin() * 50.0).collect();
        let e = TimeSeries::new(t.clone(), vec!["ankle".into()], vec![x.clone()]).unwrap();
        let p = TimeSeries::new(
            t,
            vec!["ankle".into()],
            vec![x.iter().map(|v| 0.5 * v).collect()],
        )
        .unwrap();
        let stances = [
            Stance {
                start: 0.2,
                end: 0.9,
            },
            Stance {
                start: 1.2,
                end: 1.9,
            },
            Stance {
                start: 2.5,
                end: 3.5,
            },
        ];
        let a = moment_agreement(&p, &e, &["ankle".into()], &stances).unwrap();
        assert_eq!(a[0].per_stance.len(), 2);
        assert!((a[0].mean.r2 - 1.0).abs() < 1e-12);
        assert!(a[0].pooled.nrmsd > 0.0);
        assert!(moment_agreement(&p, &e, &["ankle".into()], &stances[2..]).is_err());
    }
}
