"""Impulso from Python: the pipeline of the ``impulso`` command on numpy arrays.

Storage files, EMG envelopes, synergies, primitives, MTU geometry from an ``.osim``, subjects,
the model, calibration and CEINMS setups; see ``docs/python.md``. Every error is an
:class:`ImpulsoError` (or a ``TypeError``/``ValueError`` for a bad array or argument) carrying the
Rust library's message, which names the file, line, MTU, DOF or field.
"""

from . import ceinms, cohort
from ._impulso import (
    CalibrationError,
    CalibrationResult,
    CeinmsError,
    FileError,
    ImpulsoError,
    Model,
    ModelError,
    MtuGeometry,
    Primitives,
    RunOutput,
    SignalError,
    Storage,
    StreamingEnvelope,
    Subject,
    Synergies,
    Trial,
    __version__,
    calibrate,
    envelope,
    fit_primitives,
    load_trial,
    mtu_geometry,
    read_storage,
    synergies,
    write_storage,
)

__all__ = [
    "CalibrationError",
    "CalibrationResult",
    "CeinmsError",
    "FileError",
    "ImpulsoError",
    "Model",
    "ModelError",
    "MtuGeometry",
    "Primitives",
    "RunOutput",
    "SignalError",
    "Storage",
    "StreamingEnvelope",
    "Subject",
    "Synergies",
    "Trial",
    "__version__",
    "calibrate",
    "ceinms",
    "cohort",
    "envelope",
    "fit_primitives",
    "load_trial",
    "mtu_geometry",
    "read_storage",
    "synergies",
    "write_storage",
]
