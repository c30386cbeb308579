"""Impulso from Python: the pipeline of the ``impulso`` command on numpy arrays.

Storage files, EMG envelopes, synergies, primitives, MTU geometry from an ``.osim``, subjects,
the model, calibration and CEINMS setups; see ``docs/python.md``. Every error is an
:class:`ImpulsoError` (or a ``TypeError``/``ValueError`` for a bad array or argument) carrying the
Rust library's message, which names the file, line, MTU, DOF or field.
"""

from ._impulso import (
    CalibrationError,
    CeinmsError,
    FileError,
    ImpulsoError,
    ModelError,
    SignalError,
    Storage,
    StreamingEnvelope,
    Synergies,
    __version__,
    envelope,
    read_storage,
    synergies,
    write_storage,
)

__all__ = [
    "CalibrationError",
    "CeinmsError",
    "FileError",
    "ImpulsoError",
    "ModelError",
    "SignalError",
    "Storage",
    "StreamingEnvelope",
    "Synergies",
    "__version__",
    "envelope",
    "read_storage",
    "synergies",
    "write_storage",
]
