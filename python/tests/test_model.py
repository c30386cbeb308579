"""Primitives, subjects, the model (whole trial and frame by frame) and CEINMS setups, against
the same independent references as the Rust tests: scipy's Gaussian fits
(fixtures/primitives/) and CEINMS 0.9's own torques (fixtures/ceinms-reference/)."""

import csv
import json
import pickle

import numpy as np
import pytest

import impulso

RT = "ceinmsrt-lowerlimb"


def test_primitive_fits_reach_the_scipy_optimum(fixtures):
    table = np.genfromtxt(fixtures / "primitives/nmf_k5_factors.csv", delimiter=",", names=True)
    percent = table["percent"]
    factors = np.array([table[f"factor{j}_mean"] for j in range(1, 6)])
    fitted = impulso.fit_primitives(factors, percent)
    scipy = list(csv.DictReader(open(fixtures / "primitives/scipy_gaussian_fits.csv")))
    for p, row, curve in zip(fitted.params, scipy, factors):
        g = p["h"] * np.exp(-((percent - p["b"]) ** 2) / (2 * p["c"] ** 2)) - p["s"]
        rmse = np.sqrt(np.mean((g - curve) ** 2))
        assert rmse <= float(row["rmse"]) * (1 + 1e-6), p["name"]
        assert abs(p["b"] - float(row["b"])) < 1e-3, p["name"]
    assert [p["single_impulse"] for p in fitted.params] == [True, True, False, False, True]
    at = fitted.evaluate(np.array([0.0, 50.0, 100.0]))
    assert at.shape == (3, 5) and at.min() >= 0 and at.max() <= 1
    again = impulso.Primitives.from_json(fitted.to_json())
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(again)).evaluate(percent), fitted.evaluate(percent))


def test_primitives_refuse_bad_input():
    with pytest.raises(ValueError, match=r"factors: expected shape \(factors, points\)"):
        impulso.fit_primitives(np.zeros(10))
    with pytest.raises(ValueError, match="factors: NaN at row 0, column 3"):
        x = np.zeros((1, 10))
        x[0, 3] = np.nan
        impulso.fit_primitives(x)


def test_subjects_load_save_and_pickle(fixtures, tmp_path):
    s = impulso.Subject.from_ceinms(
        fixtures / RT / "subjectCalibrated.xml",
        kinematics=sorted((fixtures / RT / "SplineCoeff").glob("*.bin")),
        delay=0.1,
    )
    assert s.has_kinematics and len(s.mtus) == 11 and s.electromechanical_delay == 0.1
    s.save(tmp_path / "s.json")
    assert impulso.Subject.load(tmp_path / "s.json") == s
    assert pickle.loads(pickle.dumps(s)) == s
    with pytest.raises(impulso.FileError, match="missing.json"):
        impulso.Subject.load(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"name": 1}')
    with pytest.raises(impulso.ModelError, match="bad.json"):
        impulso.Subject.load(tmp_path / "bad.json")


def test_subject_from_osim(fixtures):
    s = impulso.Subject.from_osim(fixtures / "models/gait2392_thelen2003muscle.osim", curves="ceinms")
    assert len(s.mtus) == 34 and len(s.dofs) == 6 and s.has_kinematics
    with pytest.raises(ValueError, match="curves"):
        impulso.Subject.from_osim(fixtures / "models/gait2392_thelen2003muscle.osim", curves="nope")


def run_walk36(fixtures, subject):
    trial = impulso.load_trial(fixtures / RT / "walk36")
    return trial, impulso.Model(subject).run(trial, emg_mapping=fixtures / RT / "emg_mapping.json")


@pytest.mark.parametrize(("tendon", "delay"), [("rigid", 0.0), ("elastic", 0.0), ("elastic", 0.03)])
def test_step_by_step_is_the_whole_trial_run(fixtures, tendon, delay):
    text = (fixtures / "subjects/v0/ceinmsrt_calibrated.json").read_text()
    data = json.loads(text)
    data["electromechanical_delay"] = delay
    subject = impulso.Subject.from_json(json.dumps(data)).with_tendon(tendon)
    trial, out = run_walk36(fixtures, subject)
    assert out.moments.shape == (len(out.time), 3) and out.force.shape == (len(out.time), 11)
    assert set(out.quantities) >= {"activation", "fiber_length", "force", "tendon_strain"}
    model = impulso.Model(subject, rate=100.0)
    assert model.delay_samples == round(delay * 100)
    # The whole-trial run starts with the delay line full of the first excitation.
    for _ in range(model.delay_samples):
        model.preload(out.excitation[0])
    columns = [trial.angles.names.index(d) for d in model.angle_dofs]
    for i in range(300):
        frame = model.step(trial.angles.data[i, columns], out.excitation[i])
        np.testing.assert_array_equal(frame["force"], out.force[i])
        np.testing.assert_array_equal(frame["moments"], out.moments[i])
    # Non-contiguous rows (a row of a Fortran-ordered array) are copied once and give the same.
    model.reset()
    for _ in range(model.delay_samples):
        model.preload(out.excitation[0])
    strided = np.asfortranarray(trial.angles.data[:, columns])
    assert not strided[0].flags["C_CONTIGUOUS"] and not out.excitation[0].flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(model.step(strided[0], out.excitation[0])["force"], out.force[0])
    with pytest.raises(TypeError, match="excitations: expected dtype float64, got int64"):
        model.step(strided[1], np.zeros(11, dtype=np.int64))
    with pytest.raises(ValueError, match="angles: inf at index 1"):
        model.step(np.array([0.0, np.inf, 0.0]), out.excitation[1])
    with pytest.raises(ValueError, match=r"angles: expected shape \(3,\)"):
        model.step(np.zeros(2), out.excitation[0])
    with pytest.raises(ValueError, match="needs the frame rate"):
        impulso.Model(subject).step(np.zeros(3), out.excitation[0])


def test_run_results_are_handed_over_not_copied(fixtures):
    subject = impulso.Subject.load(fixtures / "subjects/v0/ceinmsrt_calibrated.json")
    _, out = run_walk36(fixtures, subject)
    frames = len(out.time)
    # `time` is the run's own Rust buffer: numpy does not own the data, a Rust container does
    # (a copy would own its data, or be a view of another ndarray).
    assert not out.time.flags.owndata and not isinstance(out.time.base, np.ndarray)
    # A quantity is made on first read from its MTUs' columns, in Fortran order (each column
    # contiguous), handed to numpy without a further copy, and the same array at every read.
    force = out.force
    assert force.shape == (frames, 11) and force.flags.f_contiguous and force.dtype == np.float64
    assert not force.flags.owndata and not isinstance(force.base, np.ndarray)
    assert out.force is force and out.quantities["force"] is force
    # The moments too (one column per DOF).
    moments = out.moments
    assert moments.shape == (frames, 3) and moments.flags.f_contiguous and not moments.flags.owndata
    assert out.moments is moments
    # Every quantity read through the dict is the attribute.
    for name, array in out.quantities.items():
        assert getattr(out, name) is array and array.shape == (frames, 11), name
    with pytest.raises(AttributeError, match="forces"):
        out.forces


def test_the_model_names_what_is_wrong(fixtures):
    subject = impulso.Subject.load(fixtures / "subjects/v0/gait2392_subject_new.json")
    with pytest.raises(impulso.ModelError, match="walk36: EMG mapping: unknown MTU 'lat_gas_r'"):
        run_walk36(fixtures, subject)


def test_ceinms_setup_gives_ceinms_torques(fixtures, tmp_path):
    out = impulso.ceinms.run(fixtures / "ceinms/ceinmsSetup_stiff.xml", output=tmp_path / "out")
    ref = impulso.read_storage(fixtures / "ceinms-reference/outputs-stiff/Torques.sto")
    torques = out["Torques"]
    assert torques.names == ref.names
    np.testing.assert_allclose(torques.time, ref.time, atol=1e-9)
    # CEINMS printed about 6 significant digits.
    assert np.abs(torques.data - ref.data).max() < 1e-4 * np.abs(ref.data).max()
    assert (tmp_path / "out/Torques.sto").exists()
    with pytest.raises(impulso.CeinmsError, match="nothing.xml"):
        impulso.ceinms.run(tmp_path / "nothing.xml")
