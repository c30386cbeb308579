"""Many subjects at once on an existing distributed engine (Dask distributed).

Each subject's calibration, and each (subject, trial) run, is one task submitted to a
``distributed.Client``; Impulso schedules nothing itself. Every task is seeded, so the results
are those of the same calls made one after the other (``client=None`` runs them so). Results
come back as plain data (dicts of numpy arrays, a picklable :class:`impulso.Subject`).
"""

from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

from ._impulso import Model, Subject, Trial, calibrate

__all__ = ["calibrate_one", "run_one", "calibrate_cohort", "run_cohort"]


def calibrate_one(subject: Subject, trials: Sequence[Trial], options: Mapping[str, Any]) -> Dict[str, Any]:
    """One subject's :func:`impulso.calibrate` as plain data: subject, initial_value,
    best_value, status, evaluations, trials, checkpoint."""
    r = calibrate(subject, list(trials), **dict(options))
    return {
        "subject": r.subject,
        "initial_value": r.initial_value,
        "best_value": r.best_value,
        "status": r.status,
        "evaluations": r.evaluations,
        "trials": list(r.trials),
        "checkpoint": r.checkpoint,
    }


def run_one(subject: Subject, trial: Trial, options: Mapping[str, Any]) -> Dict[str, Any]:
    """One :meth:`impulso.Model.run` as plain data: time, moments, mtu_names, dof_names and
    one (frames, MTUs) array per quantity."""
    out = Model(subject).run(trial, **dict(options))
    result: Dict[str, Any] = {
        "time": out.time,
        "moments": out.moments,
        "mtu_names": list(out.mtu_names),
        "dof_names": list(out.dof_names),
    }
    result.update(out.quantities)
    return result


def calibrate_cohort(
    client: Optional[Any],
    cohort: Mapping[str, Tuple[Subject, Sequence[Trial]]],
    **options: Any,
) -> Dict[str, Dict[str, Any]]:
    """Calibrates every subject of ``cohort`` (name → (subject, calibration trials)), one task
    per subject on ``client`` (a ``distributed.Client``; ``None``: here, one after the other).
    ``options`` are :func:`impulso.calibrate`'s (give ``seed=`` for reproducible results; a
    ``progress`` callback or ``checkpoint`` path is per run, not per cohort)."""
    if client is None:
        return {name: calibrate_one(s, t, options) for name, (s, t) in cohort.items()}
    futures = {name: client.submit(calibrate_one, s, list(t), options, pure=False) for name, (s, t) in cohort.items()}
    return dict(zip(futures, client.gather(list(futures.values()))))


def run_cohort(
    client: Optional[Any],
    cohort: Mapping[str, Tuple[Subject, Sequence[Trial]]],
    **options: Any,
) -> Dict[Tuple[str, str], Dict[str, Any]]:
    """Runs the model of every subject of ``cohort`` (name → (subject, trials)) on each of its
    trials, one task per (subject, trial) on ``client`` (``None``: here, in order); the results
    by (subject name, trial name). ``options`` are :meth:`impulso.Model.run`'s."""
    jobs = [(name, s, t) for name, (s, trials) in cohort.items() for t in trials]
    if client is None:
        return {(name, t.name): run_one(s, t, options) for name, s, t in jobs}
    futures = [client.submit(run_one, s, t, options, pure=False) for _, s, t in jobs]
    return {(name, t.name): r for (name, _, t), r in zip(jobs, client.gather(futures))}
