"""MTU lengths and moment arms from the .osim against OpenSim 4.6's own
(fixtures/opensim-reference/, Muscle.getLength and Muscle.computeMomentArm along walk36)."""

import json

import numpy as np
import pytest

import impulso

ALIASES = ["hipflex", "hipadd", "hiprot", "knee", "ankle", "subtalar"]


def test_lengths_and_moment_arms_equal_opensim(fixtures):
    ref = fixtures / "opensim-reference"
    meta = json.loads((ref / "meta.json").read_text())
    table = np.genfromtxt(ref / "mtu_walk36_first10s_gait2392generic.csv", delimiter=",", names=True)[::10]
    q = np.column_stack([np.radians(table[f"q_{a}_deg"]) for a in ALIASES])
    motion = impulso.Storage(table["time_s"].copy(), q, meta["dofs"])
    teams = list(meta["team_to_osim"])
    muscles = [meta["team_to_osim"][t] for t in teams]
    g = impulso.mtu_geometry(fixtures / "models/gait2392_thelen2003muscle.osim", motion, muscles=muscles, about=meta["dofs"])
    assert g.muscles == muscles and g.coordinates == meta["dofs"]
    assert g.lengths.shape == (len(table), 34) and g.moment_arms.shape == (len(table), 34, 6)
    # time and the moment arms are Rust's own buffers handed over (a copy would own its data).
    assert not g.time.flags.owndata and not g.moment_arms.flags.owndata
    lengths = np.column_stack([table[f"L_{t}"] for t in teams])
    assert np.abs(g.lengths - lengths).max() < 1e-6
    spanned = 0
    for j, team in enumerate(teams):
        for c, alias in enumerate(ALIASES):
            name = f"MA_{team}__{alias}"
            if name in table.dtype.names:
                spanned += 1
                assert np.abs(g.moment_arms[:, j, c] - table[name]).max() < 1e-6, name
            else:
                assert np.abs(g.moment_arms[:, j, c]).max() < 1e-12, name
    assert spanned == 96


def test_a_missing_model_names_the_file(fixtures, tmp_path):
    motion = impulso.Storage(np.array([0.0, 0.01]), np.zeros((2, 1)), ["knee_angle_r"])
    with pytest.raises(impulso.FileError, match="nothing.osim"):
        impulso.mtu_geometry(tmp_path / "nothing.osim", motion)
