//! Cutting the factor time courses `H` back into stances, time-normalising them and averaging
//! them across stances (SPEC §5; the paper's "second step" of the muscle excitation primitive).
//!
//! `H` (k factors × n samples) comes from the factorisation of a matrix `V` built from several
//! files; its segment table (contracts: `segments.csv`) says which columns came from where: a
//! stance already time-normalised onto `points` samples, or a whole file at its own rate (then
//! the stances of that file are needed to cut it).

use std::collections::BTreeMap;

use crate::error::{PrimitivesError, Result};
use impulso_core::metrics::mean_sd;
use impulso_core::normalize::time_normalize;
use impulso_core::{Stance, TimeSeries};

pub use impulso_core::Segment;

/// The factor time courses `H` with their segment table, checked against each other.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Factorisation {
    names: Vec<String>,
    activations: Vec<Vec<f64>>,
    segments: Vec<Segment>,
}

/// How stance pieces are averaged into one curve per factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Averaging {
    /// Every stance weighs the same (the paper's average across trials, each trial a stance).
    #[default]
    Stances,
    /// Stances are averaged per source first, and the sources then weigh the same.
    Sources,
}

/// One stance cut out of `H`: every factor on `points` samples from 0 to 100 % of stance.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StancePiece {
    /// The source file.
    pub source: String,
    /// The segment it came from.
    pub segment: usize,
    /// The stance in the source's time, s (for a normalised segment: the segment's span).
    pub stance: Stance,
    /// `curves[j][p]`: factor `j` at point `p`.
    pub curves: Vec<Vec<f64>>,
}

/// All stance pieces of a factorisation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StanceCurves {
    /// Factor names.
    pub names: Vec<String>,
    /// Percent of stance of each point (0 … 100).
    pub percent: Vec<f64>,
    /// The pieces, in segment order.
    pub pieces: Vec<StancePiece>,
}

/// One factor averaged across stances.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FactorCurve {
    /// The factor's name.
    pub name: String,
    /// Mean curve.
    pub mean: Vec<f64>,
    /// Sample standard deviation (n − 1) across the averaged curves (0 for one curve).
    pub sd: Vec<f64>,
    /// Number of stances averaged.
    pub n_stances: usize,
    /// Mean curve of each source, in order of first appearance.
    pub by_source: Vec<SourceCurve>,
}

/// The mean curve of one factor over the stances of one source.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SourceCurve {
    /// The source file.
    pub source: String,
    /// Number of its stances.
    pub n_stances: usize,
    /// The mean curve.
    pub mean: Vec<f64>,
}

/// Every factor averaged across stances, on a common percent-of-stance axis.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FactorCurves {
    /// Percent of stance of each point (0 … 100).
    pub percent: Vec<f64>,
    /// One entry per factor.
    pub factors: Vec<FactorCurve>,
    /// How the stances were averaged.
    pub averaging: Averaging,
}

fn percent_axis(points: usize) -> Vec<f64> {
    (0..points)
        .map(|i| 100.0 * i as f64 / (points - 1) as f64)
        .collect()
}

impl Factorisation {
    /// Checks that `activations` has one row per name, all of one length, finite and
    /// non-negative, and that every segment lies inside it without overlapping another.
    pub fn new(
        names: Vec<String>,
        activations: Vec<Vec<f64>>,
        segments: Vec<Segment>,
    ) -> Result<Self> {
        if names.len() != activations.len() {
            return Err(PrimitivesError::invalid(
                "factor names",
                names.len(),
                format!("there are {} rows of activations", activations.len()),
            ));
        }
        if names.is_empty() {
            return Err(PrimitivesError::invalid(
                "factors",
                0,
                "at least one factor is needed",
            ));
        }
        let n = activations[0].len();
        for (name, row) in names.iter().zip(&activations) {
            if row.len() != n {
                return Err(impulso_core::Error::LengthMismatch {
                    what: format!("activations of '{name}'"),
                    expected: n,
                    found: row.len(),
                }
                .into());
            }
            impulso_core::error::ensure_finite(&format!("activations of '{name}'"), row)?;
            if let Some(i) = row.iter().position(|v| *v < 0.0) {
                return Err(PrimitivesError::invalid(
                    format!("activation of '{name}' at sample {i}"),
                    row[i],
                    "NMF factors are non-negative",
                ));
            }
        }
        let mut spans: Vec<(usize, usize, usize)> = Vec::with_capacity(segments.len());
        for (index, s) in segments.iter().enumerate() {
            let fail = |reason: String| PrimitivesError::Segment {
                segment: index,
                source_name: s.source.clone(),
                reason,
            };
            if s.n_samples < 2 {
                return Err(fail(format!(
                    "{} samples; at least 2 are needed",
                    s.n_samples
                )));
            }
            if s.first_sample + s.n_samples > n {
                return Err(fail(format!(
                    "samples {}..{} are beyond the {n} columns of H",
                    s.first_sample,
                    s.first_sample + s.n_samples
                )));
            }
            if !(s.start_s.is_finite() && s.end_s.is_finite() && s.end_s > s.start_s) {
                return Err(fail(format!(
                    "span [{}, {}] s is empty",
                    s.start_s, s.end_s
                )));
            }
            spans.push((s.first_sample, s.first_sample + s.n_samples, index));
        }
        spans.sort_unstable();
        for w in spans.windows(2) {
            if w[1].0 < w[0].1 {
                let s = &segments[w[1].2];
                return Err(PrimitivesError::Segment {
                    segment: w[1].2,
                    source_name: s.source.clone(),
                    reason: format!("overlaps segment {}", w[0].2),
                });
            }
        }
        Ok(Factorisation {
            names,
            activations,
            segments,
        })
    }

    /// Factor names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Row `j` of `H`.
    ///
    /// # Panics
    ///
    /// If `j` is not below the number of primitives.
    pub fn activation(&self, j: usize) -> &[f64] {
        &self.activations[j]
    }

    /// The segment table.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Multiplies row `j` of `H` by `scale[j]` (to move the NMF's free scale between `W` and
    /// `H`; see [`crate::Weights::unit_peak_scales`]). Scales must be positive and finite.
    pub fn rescale(&mut self, scale: &[f64]) -> Result<()> {
        if scale.len() != self.names.len() {
            return Err(PrimitivesError::invalid(
                "scales",
                scale.len(),
                format!("one per factor ({}) is needed", self.names.len()),
            ));
        }
        for (j, (row, &s)) in self.activations.iter_mut().zip(scale).enumerate() {
            if !(s.is_finite() && s > 0.0) {
                return Err(PrimitivesError::invalid(
                    format!("scale of '{}'", self.names[j]),
                    s,
                    "must be positive and finite",
                ));
            }
            row.iter_mut().for_each(|v| *v *= s);
        }
        Ok(())
    }

    /// Cuts `H` into stances, each on `points` samples over 0–100 % of stance (cubic spline,
    /// [`impulso_core::normalize`]). A normalised segment is one stance (resampled when it
    /// has another number of points); a whole-file segment is cut at the stances of its source
    /// found in `stances` that lie inside it.
    pub fn stance_curves(
        &self,
        stances: &BTreeMap<String, Vec<Stance>>,
        points: usize,
    ) -> Result<StanceCurves> {
        if points < 2 {
            return Err(PrimitivesError::invalid(
                "points",
                points,
                "must be at least 2",
            ));
        }
        let mut pieces = Vec::new();
        for (index, segment) in self.segments.iter().enumerate() {
            let block = |i: usize| {
                self.activations[i][segment.first_sample..segment.first_sample + segment.n_samples]
                    .to_vec()
            };
            let columns: Vec<Vec<f64>> = (0..self.names.len()).map(block).collect();
            if segment.normalised {
                let curves = if segment.n_samples == points {
                    columns
                } else {
                    let series = TimeSeries::new(
                        percent_axis(segment.n_samples),
                        self.names.clone(),
                        columns,
                    )?;
                    time_normalize(
                        &series,
                        Stance {
                            start: 0.0,
                            end: 100.0,
                        },
                        points,
                    )?
                    .columns()
                    .to_vec()
                };
                pieces.push(StancePiece {
                    source: segment.source.clone(),
                    segment: index,
                    stance: Stance {
                        start: segment.start_s,
                        end: segment.end_s,
                    },
                    curves,
                });
                continue;
            }
            let found =
                stances
                    .get(&segment.source)
                    .ok_or_else(|| PrimitivesError::MissingStances {
                        segment: index,
                        source_name: segment.source.clone(),
                    })?;
            let dt = (segment.end_s - segment.start_s) / (segment.n_samples - 1) as f64;
            let time = (0..segment.n_samples)
                .map(|i| segment.start_s + i as f64 * dt)
                .collect();
            let series = TimeSeries::new(time, self.names.clone(), columns)?;
            let tolerance = 1e-9 * (1.0 + segment.end_s.abs());
            for stance in found {
                if stance.start < segment.start_s - tolerance
                    || stance.end > segment.end_s + tolerance
                {
                    continue;
                }
                let cycle = time_normalize(&series, *stance, points)?;
                pieces.push(StancePiece {
                    source: segment.source.clone(),
                    segment: index,
                    stance: *stance,
                    curves: cycle.columns().to_vec(),
                });
            }
        }
        if pieces.is_empty() {
            return Err(PrimitivesError::invalid(
                "stances",
                0,
                "no stance lies inside the segments",
            ));
        }
        Ok(StanceCurves {
            names: self.names.clone(),
            percent: percent_axis(points),
            pieces,
        })
    }
}

/// Pointwise mean and SD of `curves` (all of length `points`).
fn mean_and_sd<'a>(
    curves: impl Iterator<Item = &'a [f64]> + Clone,
    points: usize,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut mean = Vec::with_capacity(points);
    let mut sd = Vec::with_capacity(points);
    let mut column = Vec::new();
    for p in 0..points {
        column.clear();
        column.extend(curves.clone().map(|c| c[p]));
        let (m, s) = mean_sd(&column)?;
        mean.push(m);
        sd.push(s);
    }
    Ok((mean, sd))
}

impl StanceCurves {
    /// Averages the pieces into one mean (and SD) curve per factor.
    pub fn average(&self, averaging: Averaging) -> Result<FactorCurves> {
        let points = self.percent.len();
        let mut sources: Vec<&str> = Vec::new();
        for piece in &self.pieces {
            if !sources.contains(&piece.source.as_str()) {
                sources.push(&piece.source);
            }
        }
        let mut factors = Vec::with_capacity(self.names.len());
        for (j, name) in self.names.iter().enumerate() {
            let mut by_source = Vec::with_capacity(sources.len());
            for source in &sources {
                let of_source = self
                    .pieces
                    .iter()
                    .filter(|p| p.source == *source)
                    .map(|p| p.curves[j].as_slice());
                let (mean, _) = mean_and_sd(of_source.clone(), points)?;
                by_source.push(SourceCurve {
                    source: source.to_string(),
                    n_stances: of_source.count(),
                    mean,
                });
            }
            let (mean, sd) = match averaging {
                Averaging::Stances => {
                    mean_and_sd(self.pieces.iter().map(|p| p.curves[j].as_slice()), points)?
                }
                Averaging::Sources => {
                    mean_and_sd(by_source.iter().map(|s| s.mean.as_slice()), points)?
                }
            };
            factors.push(FactorCurve {
                name: name.clone(),
                mean,
                sd,
                n_stances: self.pieces.len(),
                by_source,
            });
        }
        Ok(FactorCurves {
            percent: self.percent.clone(),
            factors,
            averaging,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(
        source: &str,
        first: usize,
        n: usize,
        normalised: bool,
        span: (f64, f64),
    ) -> Segment {
        Segment {
            source: source.into(),
            trial: source.into(),
            start_s: span.0,
            end_s: span.1,
            first_sample: first,
            n_samples: n,
            normalised,
        }
    }

    #[test]
    fn normalised_segments_are_cut_and_averaged() {
        // Two stances of 5 points: factor values 0..4 and 10..14.
        let h = vec![(0..5).chain(10..15).map(f64::from).collect::<Vec<_>>()];
        let segs = vec![
            segment("a", 0, 5, true, (0.0, 0.6)),
            segment("b", 5, 5, true, (1.0, 1.6)),
        ];
        let f = Factorisation::new(vec!["factor1".into()], h, segs).unwrap();
        let curves = f.stance_curves(&BTreeMap::new(), 5).unwrap();
        assert_eq!(curves.pieces.len(), 2);
        assert_eq!(curves.percent, vec![0.0, 25.0, 50.0, 75.0, 100.0]);
        let avg = curves.average(Averaging::Stances).unwrap();
        assert_eq!(avg.factors[0].mean, vec![5.0, 6.0, 7.0, 8.0, 9.0]);
        let sd = 50f64.sqrt();
        assert!(avg.factors[0].sd.iter().all(|s| (s - sd).abs() < 1e-12));
        assert_eq!(
            avg.factors[0].by_source[1].mean,
            vec![10.0, 11.0, 12.0, 13.0, 14.0]
        );
        // Resampled onto 9 points: a straight line stays one.
        let fine = f.stance_curves(&BTreeMap::new(), 9).unwrap();
        assert!((fine.pieces[0].curves[0][1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn whole_file_segments_are_cut_at_their_stances() {
        // 2 s at 100 Hz of h(t) = t; stances [0.2, 0.7] and [1.2, 1.7], one outside.
        let n = 201;
        let h = vec![(0..n).map(|i| i as f64 * 0.01).collect::<Vec<_>>()];
        let segs = vec![segment("trial.sto", 0, n, false, (0.0, 2.0))];
        let f = Factorisation::new(vec!["factor1".into()], h, segs).unwrap();
        assert!(matches!(
            f.stance_curves(&BTreeMap::new(), 101),
            Err(PrimitivesError::MissingStances { segment: 0, .. })
        ));
        let stances = BTreeMap::from([(
            "trial.sto".to_string(),
            vec![
                Stance {
                    start: 0.2,
                    end: 0.7,
                },
                Stance {
                    start: 1.2,
                    end: 1.7,
                },
                Stance {
                    start: 2.5,
                    end: 3.0,
                },
            ],
        )]);
        let curves = f.stance_curves(&stances, 101).unwrap();
        assert_eq!(curves.pieces.len(), 2);
        let second = &curves.pieces[1].curves[0];
        assert!((second[0] - 1.2).abs() < 1e-9 && (second[50] - 1.45).abs() < 1e-9);
        let by_source = curves.average(Averaging::Sources).unwrap();
        assert_eq!(by_source.factors[0].by_source.len(), 1);
        assert_eq!(by_source.factors[0].sd[0], 0.0);
    }

    #[test]
    fn bad_tables_are_rejected() {
        let h = vec![vec![0.0; 10]];
        let names = vec!["factor1".to_string()];
        let beyond = vec![segment("a", 5, 6, true, (0.0, 1.0))];
        assert!(matches!(
            Factorisation::new(names.clone(), h.clone(), beyond),
            Err(PrimitivesError::Segment { segment: 0, .. })
        ));
        let overlapping = vec![
            segment("a", 0, 5, true, (0.0, 1.0)),
            segment("b", 4, 5, true, (0.0, 1.0)),
        ];
        assert!(matches!(
            Factorisation::new(names.clone(), h.clone(), overlapping),
            Err(PrimitivesError::Segment { segment: 1, .. })
        ));
        let negative = vec![vec![0.0, -1.0, 0.0]];
        assert!(Factorisation::new(names, negative, vec![]).is_err());
    }
}
