"""Storage files to and from numpy."""

import numpy as np
import pytest

import impulso


def test_ik_reads_in_radians_with_names_and_units(fixtures):
    sto = impulso.read_storage(fixtures / "ceinmsrt-lowerlimb/walk36/ik.sto")
    raw = impulso.read_storage(fixtures / "ceinmsrt-lowerlimb/walk36/ik.sto", radians=False)
    assert sto.data.shape == (sto.time.size, len(sto.names))
    assert "knee_angle_r" in sto.names
    j = sto.names.index("knee_angle_r")
    if raw.in_degrees:
        assert sto.units[j] == "radian" and raw.units[j] == "degree"
        np.testing.assert_array_equal(sto.data[:, j], np.deg2rad(raw.data[:, j]))
    assert np.all(np.diff(sto.time) > 0)


def test_write_then_read_gives_the_same_numbers(tmp_path):
    rng = np.random.default_rng(3)
    time = np.arange(50) / 100.0
    data = rng.standard_normal((50, 3))
    path = tmp_path / "x.sto"
    impulso.write_storage(path, time, data, ["a", "b", "c"], name="Test", in_degrees=True,
                          header=["written by a test"])
    back = impulso.read_storage(path, radians=False)
    assert back.name == "Test" and back.in_degrees and back.header == ["written by a test"]
    assert back.names == ["a", "b", "c"]
    np.testing.assert_array_equal(back.time, time)
    np.testing.assert_array_equal(back.data, data)


def test_parse_errors_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.sto"
    bad.write_text("x\nversion=1\nendheader\ntime\ta\n0\t1\n0.1\tnope\n")
    with pytest.raises(impulso.FileError, match=r"bad\.sto:6:") as info:
        impulso.read_storage(bad)
    assert isinstance(info.value, impulso.ImpulsoError)
    with pytest.raises(impulso.FileError, match="missing.sto"):
        impulso.read_storage(tmp_path / "missing.sto")


def test_write_refuses_bad_arrays(tmp_path):
    time = np.arange(4) / 10
    with pytest.raises(ValueError, match=r"data: expected shape \(4, 2\)"):
        impulso.write_storage(tmp_path / "y.sto", time, np.zeros((4, 3)), ["a", "b"])
    with pytest.raises(TypeError, match="data: expected dtype float64, got int64"):
        impulso.write_storage(tmp_path / "y.sto", time, np.zeros((4, 2), dtype=np.int64), ["a", "b"])
    data = np.zeros((4, 2))
    data[2, 1] = np.nan
    with pytest.raises(ValueError, match="data: NaN at row 2, column 1"):
        impulso.write_storage(tmp_path / "y.sto", time, data, ["a", "b"])
    with pytest.raises(ValueError, match="time"):
        impulso.write_storage(tmp_path / "y.sto", time[::-1].copy(), np.zeros((4, 2)), ["a", "b"])


def test_storages_and_trials_pickle(fixtures):
    import pickle

    trial = impulso.load_trial(fixtures / "ceinmsrt-lowerlimb/walk36")
    again = pickle.loads(pickle.dumps(trial))
    assert again.name == trial.name and again.stances == trial.stances
    for part in ("angles", "moments", "emg", "grf"):
        a, b = getattr(again, part), getattr(trial, part)
        assert a.names == b.names and a.units == b.units
        np.testing.assert_array_equal(a.data, b.data)
        np.testing.assert_array_equal(a.time, b.time)
