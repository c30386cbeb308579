//! Muscle synergies (`impulso-nmf`): `synergies(V, k=… | vaf=…)` → W, H, VAF.

use impulso_nmf::{EnvelopeMatrix, Init, NmfSettings, RankChoice, Solver, Stopping, select_rank};
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{self, Input};
use crate::errors::{Raise, SignalError};

/// A factorisation V ≈ W·H. Unpacks as `W, H, vaf = synergies(...)`.
#[pyclass(frozen, get_all, module = "impulso")]
pub(crate) struct Synergies {
    /// Weights, (groups, k), non-negative.
    #[pyo3(name = "W")]
    w: Py<PyArray2<f64>>,
    /// Activation factors, (k, samples), non-negative, each row of unit Euclidean norm.
    #[pyo3(name = "H")]
    h: Py<PyArray2<f64>>,
    /// Uncentred variance accounted for, 1 − ‖V − WH‖²/‖V‖².
    vaf: f64,
    /// Centred VAF (each group's mean removed).
    vaf_centred: f64,
    /// Iterations of the kept start.
    iterations: usize,
    /// Whether the kept start converged before `max_iter`.
    converged: bool,
    /// The row names of V.
    groups: Vec<String>,
    /// With `vaf=`: the uncentred VAF of every k = 1..m, as (k, vaf) pairs; else empty.
    curve: Vec<(usize, f64)>,
}

#[pymethods]
impl Synergies {
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyIterator>> {
        PyTuple::new(
            py,
            [
                self.w.clone_ref(py).into_any(),
                self.h.clone_ref(py).into_any(),
                self.vaf.into_pyobject(py)?.into_any().unbind(),
            ],
        )?
        .try_iter()
    }

    fn __repr__(&self) -> String {
        format!(
            "Synergies(k={}, vaf={:.6}, iterations={}, converged={})",
            self.curve.len().max(1).min(self.groups.len()),
            self.vaf,
            self.iterations,
            self.converged
        )
    }
}

pub(crate) fn choice<T: Copy>(name: &str, given: &str, options: &[(&str, T)]) -> PyResult<T> {
    options
        .iter()
        .find(|(n, _)| *n == given)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
            PyValueError::new_err(format!("{name}: expected one of {names:?}, got {given:?}"))
        })
}

/// Non-negative matrix factorisation of V (groups × samples, the paper's orientation; a
/// scikit-learn X is V.T) with `k` factors, or the smallest k whose VAF reaches `vaf`.
/// HALS (scikit-learn's `solver='cd'`) by default; `stopping='violation'` with `starts=1` is
/// scikit-learn's own stopping rule.
#[pyfunction]
#[pyo3(signature = (v, k = None, *, vaf = None, groups = None, solver = "hals", init = "nndsvda", starts = 4, seed = 0, tol = 1e-6, stopping = "relative", max_iter = 1000))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn synergies(
    py: Python<'_>,
    v: &Bound<'_, PyAny>,
    k: Option<usize>,
    vaf: Option<f64>,
    groups: Option<Vec<String>>,
    solver: &str,
    init: &str,
    starts: usize,
    seed: u64,
    tol: f64,
    stopping: &str,
    max_iter: usize,
) -> PyResult<Synergies> {
    let rank = match (k, vaf) {
        (Some(k), None) => RankChoice::Fixed(k),
        (None, Some(t)) => RankChoice::Threshold(t),
        _ => return Err(PyValueError::new_err("give exactly one of k= and vaf=")),
    };
    let input = Input::new(v, "V")?;
    input.expect_ndim(&[2], "(groups, samples)")?;
    let (m, n) = (input.shape()[0], input.shape()[1]);
    let groups = groups.unwrap_or_else(|| (0..m).map(|i| format!("group{i}")).collect());
    if groups.len() != m {
        return Err(PyValueError::new_err(format!(
            "groups: expected {m} names (one per row of V), got {}",
            groups.len()
        )));
    }
    let values = input.values()?;
    let mut data = vec![0.0; m * n];
    for (i, row) in values.chunks(n.max(1)).enumerate() {
        for (j, x) in row.iter().enumerate() {
            data[j * m + i] = *x;
        }
    }
    let template = NmfSettings {
        rank: k.unwrap_or(1),
        solver: choice(
            "solver",
            solver,
            &[
                ("hals", Solver::Hals),
                ("multiplicative", Solver::Multiplicative),
            ],
        )?,
        init: choice(
            "init",
            init,
            &[
                ("nndsvd", Init::Nndsvd),
                ("nndsvda", Init::Nndsvda),
                ("random", Init::Random),
            ],
        )?,
        starts,
        seed,
        stopping: choice(
            "stopping",
            stopping,
            &[
                ("relative", Stopping::RelativeLoss { tol }),
                ("violation", Stopping::Violation { tol }),
            ],
        )?,
        max_iterations: max_iter,
    };
    let (f, curve) = py
        .detach(|| {
            let matrix = EnvelopeMatrix::from_column_major(groups, data)?;
            match rank {
                RankChoice::Fixed(_) => template
                    .check()?
                    .factorise(&matrix)
                    .map(|f| (f, Vec::new())),
                RankChoice::Threshold(_) => select_rank(&matrix, &template, rank, |_| {})
                    .map(|s| (s.chosen, s.curve.iter().map(|p| (p.rank, p.vaf)).collect())),
            }
        })
        .raise::<SignalError>()?;
    let r = f.rank();
    let w: Vec<f64> = (0..m)
        .flat_map(|g| (0..r).map(move |j| (g, j)))
        .map(|(g, j)| f.weight(g, j))
        .collect();
    let h: Vec<f64> = (0..r).flat_map(|j| f.activation(j)).collect();
    Ok(Synergies {
        w: arrays::matrix(py, m, r, w)?.unbind(),
        h: arrays::matrix(py, r, n, h)?.unbind(),
        vaf: f.vaf,
        vaf_centred: f.vaf_centred,
        iterations: f.iterations,
        converged: f.converged,
        groups: f.groups().to_vec(),
        curve,
    })
}
