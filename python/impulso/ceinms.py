"""CEINMS 0.9 setups run with Impulso (``impulso ceinms run``)."""

from ._impulso import ceinms_run as run

__all__ = ["run"]
