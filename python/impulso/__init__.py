"""Impulso from Python: the pipeline of the ``impulso`` command on numpy arrays.

Storage files, envelopes, synergies, primitives, MTU geometry from an ``.osim``, subjects, the
model, calibration and CEINMS setups; see ``docs/python.md``.
"""

from ._impulso import __version__

__all__ = ["__version__"]
