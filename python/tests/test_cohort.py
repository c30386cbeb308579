"""A cohort (subjects × trials) on a local Dask cluster of two worker processes gives exactly
the serial results."""

import json

import numpy as np
import pytest

import impulso
from impulso import cohort

distributed = pytest.importorskip("distributed")

RT = "ceinmsrt-lowerlimb"


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as c:
            yield c


def subjects(fixtures):
    base = impulso.Subject.load(fixtures / "subjects/v0/ceinmsrt_calibrated.json")
    walk36 = impulso.load_trial(fixtures / RT / "walk36")
    walk45 = impulso.load_trial(fixtures / RT / "walk45")
    return {"rigid": (base, [walk36, walk45]), "elastic": (base.with_tendon("elastic"), [walk45])}


def test_cohort_on_two_workers_equals_serial(fixtures, client):
    assert len(client.scheduler_info()["workers"]) == 2
    group = subjects(fixtures)
    options = dict(stances=[3], emg_mapping=fixtures / RT / "emg_mapping.json", max_evaluations=2000, seed=7)
    parallel = cohort.calibrate_cohort(client, group, **options)
    serial = cohort.calibrate_cohort(None, group, **options)
    assert parallel.keys() == serial.keys() == group.keys()
    for name in group:
        assert parallel[name]["best_value"] == serial[name]["best_value"]
        assert parallel[name]["subject"] == serial[name]["subject"]
        # The whole annealing state, the wall time apart.
        state = [json.loads(r[name]["checkpoint"]) for r in (parallel, serial)]
        assert [s.pop("elapsed_seconds") > 0 for s in state] == [True, True]
        assert state[0] == state[1]
    calibrated = {name: (parallel[name]["subject"], group[name][1]) for name in group}
    mapping = fixtures / RT / "emg_mapping.json"
    runs = cohort.run_cohort(client, calibrated, emg_mapping=mapping)
    alone = cohort.run_cohort(None, calibrated, emg_mapping=mapping)
    assert sorted(runs) == sorted(alone) == [("elastic", "walk45"), ("rigid", "walk36"), ("rigid", "walk45")]
    for key in runs:
        np.testing.assert_array_equal(runs[key]["moments"], alone[key]["moments"])
        np.testing.assert_array_equal(runs[key]["force"], alone[key]["force"])
