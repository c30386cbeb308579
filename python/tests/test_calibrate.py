"""Calibration: reproducible, resumable exactly, stopped cleanly by a raising callback or Ctrl-C
with the best subject and the checkpoint kept."""

import os
import signal

import pytest

import impulso

RT = "ceinmsrt-lowerlimb"


@pytest.fixture
def problem(fixtures):
    subject = impulso.Subject.load(fixtures / "subjects/v0/ceinmsrt_calibrated.json")
    trial = impulso.load_trial(fixtures / RT / "walk36")
    options = dict(stances=[10, 20], emg_mapping=fixtures / RT / "emg_mapping.json", max_evaluations=6000, seed=3)
    return subject, trial, options


def test_calibration_lowers_the_objective_and_repeats(problem):
    subject, trial, options = problem
    calls = []
    result = impulso.calibrate(subject, [trial], progress=calls.append, **options)
    assert result.trials == ["walk36#10", "walk36#20"]
    assert result.best_value < result.initial_value
    assert result.evaluations == 6000 and result.status == "BudgetExhausted"
    assert calls and calls[-1]["evaluations"] == 6000
    again = impulso.calibrate(subject, [trial], **options)
    assert again.best_value == result.best_value and again.subject == result.subject


def stop_with(action):
    def callback(progress):
        if progress["evaluations"] > 0:
            action()
    return callback


def test_a_raising_callback_stops_cleanly(problem):
    subject, trial, options = problem

    def boom():
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom") as raised:
        impulso.calibrate(subject, [trial], progress=stop_with(boom), **options)
    assert raised.value.result.status == "Stopped"
    assert raised.value.result.evaluations < 6000


def test_ctrl_c_stops_cleanly_and_the_checkpoint_resumes_exactly(problem, tmp_path):
    subject, trial, options = problem
    full = impulso.calibrate(subject, [trial], **options)
    checkpoint = tmp_path / "run.checkpoint.json"
    with pytest.raises(KeyboardInterrupt, match="stopped cleanly") as raised:
        impulso.calibrate(
            subject, [trial], progress=stop_with(lambda: os.kill(os.getpid(), signal.SIGINT)),
            checkpoint=checkpoint, **options,
        )
    partial = raised.value.result
    assert partial.status == "Stopped" and partial.evaluations < 6000
    assert isinstance(partial.subject, impulso.Subject) and checkpoint.exists()
    resumed = impulso.calibrate(subject, [trial], resume=checkpoint, **options)
    assert resumed.best_value == full.best_value and resumed.subject == full.subject


def test_bad_calibration_arguments(problem):
    subject, trial, options = problem
    with pytest.raises(ValueError, match="stance 99 asked for"):
        impulso.calibrate(subject, [trial], **{**options, "stances": [99]})
    with pytest.raises(TypeError, match="progress: expected a callable"):
        impulso.calibrate(subject, [trial], progress=3, **options)
    with pytest.raises(ValueError, match="lead_in"):
        impulso.calibrate(subject, [trial], lead_in=-1.0, **options)


def test_the_gil_is_released_while_annealing(problem):
    import threading
    import time

    subject, trial, options = problem
    worker = threading.Thread(target=impulso.calibrate, args=(subject, [trial]), kwargs=options)
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # With the GIL held for the whole run this loop could not have gone round.
    assert ticks > 20
