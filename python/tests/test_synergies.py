"""Synergies against scikit-learn's NMF (init='nndsvda', solver='cd'), run live on the
fixture's real envelopes, as fixtures/nmf/ holds it for the Rust tests."""

import numpy as np
import pytest
from sklearn.decomposition import NMF

import impulso


def envelopes(fixtures):
    sto = impulso.read_storage(fixtures / "ceinmsrt-lowerlimb/walk36/emgFilt.sto")
    return np.clip(sto.data.T, 0.0, None), sto.names


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
@pytest.mark.parametrize(("k", "iterations", "within"), [(2, 60, 1e-9), (3, 200, 1e-6), (4, 200, 1e-6)])
def test_same_algorithm_same_numbers_as_scikit_learn(fixtures, k, iterations, within):
    # The same number of the same coordinate-descent iterations from the same NNDSVDa start
    # (rounding grows over the iterations for k > 2: the Rust tests' 1e-6 there).
    v, names = envelopes(fixtures)
    model = NMF(n_components=k, init="nndsvda", solver="cd", tol=1e-12, max_iter=iterations, random_state=0)
    activations = model.fit_transform(v.T)
    expected = 1 - np.sum((v.T - activations @ model.components_) ** 2) / np.sum(v**2)
    assert model.n_iter_ == iterations
    result = impulso.synergies(v, k, groups=names, starts=1, stopping="violation", tol=1e-12, max_iter=iterations)
    w, h, vaf = result
    assert result.iterations == iterations and not result.converged
    assert w.shape == (v.shape[0], k) and h.shape == (k, v.shape[1])
    assert abs(vaf - expected) < within, (vaf, expected)
    if k == 2:  # W·H is scikit-learn's product (each factor scaled differently).
        np.testing.assert_allclose(w @ h, (activations @ model.components_).T, atol=1e-6 * v.max())
    assert abs(vaf - (1 - np.sum((v - w @ h) ** 2) / np.sum(v**2))) < 1e-12
    assert np.all(w >= 0) and np.all(h >= 0)
    np.testing.assert_allclose(np.linalg.norm(h, axis=1), 1.0, rtol=1e-12)
    assert result.groups == names


def test_defaults_are_no_worse_than_scikit_learn(fixtures):
    v, _ = envelopes(fixtures)
    for k in (2, 3):
        model = NMF(n_components=k, init="nndsvda", solver="cd", tol=1e-4, max_iter=200, random_state=0)
        activations = model.fit_transform(v.T)
        expected = 1 - np.sum((v.T - activations @ model.components_) ** 2) / np.sum(v**2)
        assert impulso.synergies(v, k).vaf >= expected - 1e-6


def test_vaf_threshold_picks_the_smallest_k(fixtures):
    v, _ = envelopes(fixtures)
    result = impulso.synergies(v, vaf=0.9, starts=1)
    ks = [k for k, vaf in result.curve if vaf >= 0.9]
    assert result.W.shape[1] == ks[0]
    assert result.vaf >= 0.9


def test_bad_input():
    v = np.ones((3, 20))
    with pytest.raises(ValueError, match="exactly one of k= and vaf="):
        impulso.synergies(v)
    with pytest.raises(impulso.SignalError, match="VAF threshold"):
        impulso.synergies(v, vaf=1.5)
    neg = v.copy()
    neg[1, 4] = -1.0
    with pytest.raises(impulso.SignalError, match="group1"):
        impulso.synergies(neg, 2)
    with pytest.raises(ValueError, match="solver: expected one of"):
        impulso.synergies(v, 2, solver="als")
