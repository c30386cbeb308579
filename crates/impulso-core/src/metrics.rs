//! Validation metrics exactly as SPEC §10 defines them.
//!
//! * `R²` is the square of Pearson's correlation coefficient between the two curves.
//! * `NRMSD = √(mean (x̂ − x)²) / (max(x̂, x) − min(x̂, x))`, the maximum and minimum taken over
//!   both curves together.
//!
//! The paper's acceptance bars are [`R2_ACCEPTABLE`] and [`NRMSD_ACCEPTABLE`].
//!
//! ```
//! use impulso_core::metrics::{nrmsd, r_squared};
//! let experimental = [0.0, 1.0, 2.0, 3.0];
//! let predicted = [0.0, 2.0, 4.0, 6.0];
//! assert!((r_squared(&predicted, &experimental).unwrap() - 1.0).abs() < 1e-12);
//! // RMS difference √3.5 over a range of 6.
//! assert!((nrmsd(&predicted, &experimental).unwrap() - 3.5f64.sqrt() / 6.0).abs() < 1e-12);
//! ```

use crate::error::{Error, Result, ensure_finite};

/// The paper's bar for an acceptable R² (at least).
pub const R2_ACCEPTABLE: f64 = 0.7;
/// The paper's bar for an acceptable NRMSD (at most).
pub const NRMSD_ACCEPTABLE: f64 = 0.3;

fn check_pair(predicted: &[f64], experimental: &[f64]) -> Result<()> {
    if predicted.len() != experimental.len() {
        return Err(Error::LengthMismatch {
            what: "predicted curve".into(),
            expected: experimental.len(),
            found: predicted.len(),
        });
    }
    if predicted.len() < 2 {
        return Err(Error::TooShort {
            what: "a validation metric".into(),
            needed: 2,
            got: predicted.len(),
        });
    }
    ensure_finite("predicted curve", predicted)?;
    ensure_finite("experimental curve", experimental)
}

/// Pearson's correlation coefficient.
pub fn pearson(predicted: &[f64], experimental: &[f64]) -> Result<f64> {
    check_pair(predicted, experimental)?;
    let n = predicted.len() as f64;
    let mp = predicted.iter().sum::<f64>() / n;
    let me = experimental.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (p, e) in predicted.iter().zip(experimental) {
        let (dp, de) = (p - mp, e - me);
        sxy += dp * de;
        sxx += dp * dp;
        syy += de * de;
    }
    if sxx == 0.0 {
        return Err(Error::Constant("predicted curve".into()));
    }
    if syy == 0.0 {
        return Err(Error::Constant("experimental curve".into()));
    }
    Ok(sxy / (sxx * syy).sqrt())
}

/// R², the square of Pearson's r.
pub fn r_squared(predicted: &[f64], experimental: &[f64]) -> Result<f64> {
    pearson(predicted, experimental).map(|r| r * r)
}

/// Root-mean-square difference.
pub fn rmse(predicted: &[f64], experimental: &[f64]) -> Result<f64> {
    check_pair(predicted, experimental)?;
    let sse: f64 = predicted
        .iter()
        .zip(experimental)
        .map(|(p, e)| (p - e) * (p - e))
        .sum();
    Ok((sse / predicted.len() as f64).sqrt())
}

/// NRMSD: RMS difference over the range spanned by both curves.
pub fn nrmsd(predicted: &[f64], experimental: &[f64]) -> Result<f64> {
    let rms = rmse(predicted, experimental)?;
    let (lo, hi) = predicted
        .iter()
        .chain(experimental)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if hi == lo {
        return Err(Error::Constant("both curves".into()));
    }
    Ok(rms / (hi - lo))
}

/// R² and NRMSD of one comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Agreement {
    /// Square of Pearson's r.
    pub r2: f64,
    /// Normalised root-mean-square difference.
    pub nrmsd: f64,
}

impl Agreement {
    /// Both metrics of `predicted` against `experimental`.
    pub fn between(predicted: &[f64], experimental: &[f64]) -> Result<Self> {
        Ok(Agreement {
            r2: r_squared(predicted, experimental)?,
            nrmsd: nrmsd(predicted, experimental)?,
        })
    }

    /// True when both of the paper's bars are met.
    pub fn acceptable(&self) -> bool {
        self.r2 >= R2_ACCEPTABLE && self.nrmsd <= NRMSD_ACCEPTABLE
    }
}

/// Mean and (sample, n − 1) standard deviation.
pub fn mean_sd(values: &[f64]) -> Result<(f64, f64)> {
    if values.is_empty() {
        return Err(Error::Empty("values".into()));
    }
    ensure_finite("values", values)?;
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() == 1 {
        return Ok((mean, 0.0));
    }
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    Ok((mean, var.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_curves_are_errors_not_nan() {
        assert!(matches!(
            r_squared(&[1.0, 1.0], &[0.0, 1.0]),
            Err(Error::Constant(_))
        ));
        assert!(matches!(
            nrmsd(&[1.0, 1.0], &[1.0, 1.0]),
            Err(Error::Constant(_))
        ));
        assert!(r_squared(&[1.0], &[1.0]).is_err());
        assert!(r_squared(&[1.0, f64::NAN], &[1.0, 2.0]).is_err());
    }

    #[test]
    fn anticorrelation_has_r2_one() {
        let a = [1.0, 2.0, 3.0];
        let b = [3.0, 2.0, 1.0];
        assert!((r_squared(&a, &b).unwrap() - 1.0).abs() < 1e-12);
        assert!(pearson(&a, &b).unwrap() < 0.0);
    }

    #[test]
    fn mean_and_sd() {
        let (m, s) = mean_sd(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(m, 2.5);
        assert!((s - 1.2909944487358056).abs() < 1e-12);
    }
}
