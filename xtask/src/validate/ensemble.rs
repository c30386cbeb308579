//! Ensemble curves: stances time-normalised onto 0–100 % and averaged point by point
//! (the paper's ensemble averages, mean ± SD).

use anyhow::{Result, ensure};
use impulso_core::metrics::mean_sd;
use impulso_core::normalize::STANCE_POINTS;

/// Percent of stance of each of the 101 points.
pub fn percent_axis() -> Vec<f64> {
    (0..STANCE_POINTS)
        .map(|i| 100.0 * i as f64 / (STANCE_POINTS - 1) as f64)
        .collect()
}

/// The mean and sample SD (n − 1) of several curves of one length.
#[derive(Debug, Clone, PartialEq)]
pub struct Ensemble {
    /// Mean curve.
    pub mean: Vec<f64>,
    /// Sample standard deviation at each point (0 for one curve).
    pub sd: Vec<f64>,
    /// Number of curves.
    pub n: usize,
}

impl Ensemble {
    /// Mean and SD point by point; every curve must have the same length.
    pub fn of(curves: &[Vec<f64>]) -> Result<Self> {
        ensure!(!curves.is_empty(), "an ensemble needs at least one curve");
        let len = curves[0].len();
        ensure!(
            curves.iter().all(|c| c.len() == len),
            "the curves of an ensemble differ in length"
        );
        let mut mean = Vec::with_capacity(len);
        let mut sd = Vec::with_capacity(len);
        let mut column = vec![0.0; curves.len()];
        for p in 0..len {
            for (v, c) in column.iter_mut().zip(curves) {
                *v = c[p];
            }
            let (m, s) = mean_sd(&column)?;
            mean.push(m);
            sd.push(s);
        }
        Ok(Ensemble {
            mean,
            sd,
            n: curves.len(),
        })
    }

    /// Mean + SD (the paper's "upper SD" curve).
    pub fn upper(&self) -> Vec<f64> {
        self.mean.iter().zip(&self.sd).map(|(m, s)| m + s).collect()
    }

    /// Mean − SD (the paper's "lower SD" curve).
    pub fn lower(&self) -> Vec<f64> {
        self.mean.iter().zip(&self.sd).map(|(m, s)| m - s).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sample_sd() {
        let e = Ensemble::of(&[vec![1.0, 2.0], vec![3.0, 2.0]]).unwrap();
        assert_eq!(e.mean, vec![2.0, 2.0]);
        assert!((e.sd[0] - 2f64.sqrt()).abs() < 1e-12 && e.sd[1] == 0.0);
        assert_eq!(e.upper()[0], 2.0 + 2f64.sqrt());
        assert!(Ensemble::of(&[vec![1.0], vec![1.0, 2.0]]).is_err());
        assert!(Ensemble::of(&[]).is_err());
    }
}
