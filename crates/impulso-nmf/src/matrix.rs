//! The matrix V of envelopes: m muscle groups (rows) × n samples (columns), every value finite
//! and ≥ 0, stored column by column so that one sample of all groups is one contiguous slice
//! and a block of samples is one contiguous block of memory (what the solver streams through).

use faer::MatRef;

use crate::error::{NmfError, Result};

/// Columns per block in every pass over V. Fixed, so that sums are formed in the same order
/// whatever the number of threads: results are identical for identical inputs and seeds.
pub(crate) const BLOCK: usize = 512;

/// Blocks per rayon task: a few thousand samples, below which threads cost more than they
/// save (16 × 4000 runs on one thread, 16 × 10⁶ on all).
pub(crate) const MIN_BLOCKS_PER_TASK: usize = 8;

/// A non-negative m × n matrix of envelopes with named rows (muscle groups).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeMatrix {
    groups: Vec<String>,
    n_samples: usize,
    /// Column-major: sample `j` of every group is `data[j * m..(j + 1) * m]`.
    data: Vec<f64>,
    sum_of_squares: f64,
    centred_sum_of_squares: f64,
    mean: f64,
}

impl EnvelopeMatrix {
    /// Builds V from one row per muscle group (`rows[i][j]` = group `i` at sample `j`).
    ///
    /// Every value must be finite and ≥ 0; the error names the group and the sample.
    pub fn from_rows(groups: Vec<String>, rows: &[Vec<f64>]) -> Result<Self> {
        if rows.len() != groups.len() {
            return Err(NmfError::Shape {
                what: "rows of the envelope matrix".into(),
                expected: format!("{} (one per muscle group)", groups.len()),
                found: rows.len().to_string(),
            });
        }
        let n = rows.first().map_or(0, Vec::len);
        for (i, row) in rows.iter().enumerate() {
            if row.len() != n {
                return Err(NmfError::Shape {
                    what: format!("samples of muscle group '{}'", groups[i]),
                    expected: n.to_string(),
                    found: row.len().to_string(),
                });
            }
        }
        let m = groups.len();
        let mut data = vec![0.0; m * n];
        for (i, row) in rows.iter().enumerate() {
            for (j, &value) in row.iter().enumerate() {
                data[j * m + i] = value;
            }
        }
        Self::from_column_major(groups, data)
    }

    /// Builds V from column-major data (`data[j * m + i]` = group `i` at sample `j`).
    pub fn from_column_major(groups: Vec<String>, data: Vec<f64>) -> Result<Self> {
        let m = groups.len();
        if m == 0 {
            return Err(NmfError::Empty("the list of muscle groups".into()));
        }
        if data.is_empty() {
            return Err(NmfError::Empty("the matrix of envelopes".into()));
        }
        if !data.len().is_multiple_of(m) {
            return Err(NmfError::Shape {
                what: "column-major envelope data".into(),
                expected: format!("a multiple of {m} values"),
                found: data.len().to_string(),
            });
        }
        for (i, name) in groups.iter().enumerate() {
            if groups[..i].contains(name) {
                return Err(NmfError::invalid(
                    "muscle groups",
                    name,
                    "appears twice: every row of V needs its own name",
                ));
            }
        }
        if let Some(at) = data.iter().position(|v| !v.is_finite() || *v < 0.0) {
            let (group, sample, value) = (at % m, at / m, data[at]);
            if !value.is_finite() {
                return Err(NmfError::NonFinite {
                    what: "the matrix of envelopes".into(),
                    group,
                    sample,
                    value,
                });
            }
            return Err(NmfError::Negative {
                source_name: "the matrix of envelopes".into(),
                group: groups[group].clone(),
                row: sample,
                time: None,
                value,
            });
        }
        let n = data.len() / m;
        // Sums by blocks, then over blocks: accurate and independent of threads.
        let block_sums = |f: &dyn Fn(usize, f64) -> f64| -> f64 {
            data.chunks(BLOCK * m)
                .map(|c| c.iter().enumerate().map(|(e, &v)| f(e % m, v)).sum::<f64>())
                .sum()
        };
        let total = block_sums(&|_, v| v);
        let mut row_means = vec![0.0; m];
        for c in data.chunks(BLOCK * m) {
            let mut partial = vec![0.0; m];
            for (e, &v) in c.iter().enumerate() {
                partial[e % m] += v;
            }
            for (r, p) in row_means.iter_mut().zip(partial) {
                *r += p;
            }
        }
        for r in &mut row_means {
            *r /= n as f64;
        }
        let sum_of_squares = block_sums(&|_, v| v * v);
        let centred_sum_of_squares = block_sums(&|i, v| (v - row_means[i]) * (v - row_means[i]));
        Ok(EnvelopeMatrix {
            groups,
            n_samples: n,
            data,
            sum_of_squares,
            centred_sum_of_squares,
            mean: total / (m * n) as f64,
        })
    }

    /// Number of muscle groups m (rows).
    pub fn n_groups(&self) -> usize {
        self.groups.len()
    }

    /// Number of samples n (columns).
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The names of the muscle groups, in row order.
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    /// Group `group` at sample `sample`.
    pub fn get(&self, group: usize, sample: usize) -> f64 {
        self.data[sample * self.groups.len() + group]
    }

    /// All groups at one sample.
    pub fn sample(&self, sample: usize) -> &[f64] {
        let m = self.groups.len();
        &self.data[sample * m..(sample + 1) * m]
    }

    /// One muscle group over all samples (a copy: rows are strided).
    pub fn row(&self, group: usize) -> Vec<f64> {
        self.data
            .iter()
            .skip(group)
            .step_by(self.groups.len())
            .copied()
            .collect()
    }

    /// The column-major data.
    pub fn data(&self) -> &[f64] {
        &self.data
    }

    /// V as a faer matrix view (m × n).
    pub fn as_mat(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.data, self.groups.len(), self.n_samples)
    }

    /// ‖V‖²_F, the denominator of the uncentred VAF.
    pub fn sum_of_squares(&self) -> f64 {
        self.sum_of_squares
    }

    /// Σ_i Σ_j (v_ij − v̄_i)², about each group's mean: the denominator of the centred VAF.
    pub fn centred_sum_of_squares(&self) -> f64 {
        self.centred_sum_of_squares
    }

    /// The mean of all values (NNDSVDa's fill value, the scale of random starts).
    pub fn mean(&self) -> f64 {
        self.mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("g{i}")).collect()
    }

    #[test]
    fn layout_and_sums() {
        let v = EnvelopeMatrix::from_rows(names(2), &[vec![1.0, 2.0, 3.0], vec![0.0, 0.0, 6.0]])
            .unwrap();
        assert_eq!(v.data(), &[1.0, 0.0, 2.0, 0.0, 3.0, 6.0]);
        assert_eq!(v.sample(2), &[3.0, 6.0]);
        assert_eq!(v.row(1), vec![0.0, 0.0, 6.0]);
        assert_eq!(v.as_mat()[(1, 2)], 6.0);
        assert_eq!(v.sum_of_squares(), 1.0 + 4.0 + 9.0 + 36.0);
        // Means 2 and 2: (1 + 0 + 1) + (4 + 4 + 16).
        assert_eq!(v.centred_sum_of_squares(), 26.0);
        assert_eq!(v.mean(), 2.0);
    }

    #[test]
    fn rejects_negative_nan_and_bad_shapes() {
        let err = EnvelopeMatrix::from_rows(names(2), &[vec![1.0, 2.0], vec![0.5, -0.1]])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("'g1'") && err.contains("sample 1") && err.contains("-0.1"),
            "{err}"
        );
        let err = EnvelopeMatrix::from_rows(names(1), &[vec![f64::NAN]]).unwrap_err();
        assert!(
            matches!(err, NmfError::NonFinite { sample: 0, .. }),
            "{err}"
        );
        assert!(EnvelopeMatrix::from_rows(names(2), &[vec![1.0], vec![1.0, 2.0]]).is_err());
        assert!(EnvelopeMatrix::from_rows(names(2), &[vec![1.0]]).is_err());
        assert!(
            EnvelopeMatrix::from_rows(vec!["a".into(), "a".into()], &[vec![1.0], vec![1.0]])
                .is_err()
        );
        assert!(EnvelopeMatrix::from_column_major(names(1), vec![]).is_err());
    }
}
