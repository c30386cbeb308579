"""Type stubs of the compiled module ``impulso._impulso`` (crates/impulso-py).

Arrays are float64 numpy arrays. An input is used in place when it is C-contiguous float64;
another float64 layout is copied once; another dtype, a wrong shape or a NaN/infinity is a
``TypeError``/``ValueError`` naming the argument.
"""

from os import PathLike
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Path = Union[str, "PathLike[str]"]
Array = npt.NDArray[np.float64]
Json = Union[Mapping[str, Any], Sequence[Any], str, Path]
"""A dict or list, JSON text, or a path to a JSON file."""
SeriesLike = Union["Storage", Path]
"""An :class:`Storage` or a path to a .sto/.mot/.csv file."""

__version__: str

class ImpulsoError(Exception):
    """Every error Impulso raises (other than TypeError/ValueError for arrays and arguments)."""

class FileError(ImpulsoError):
    """A file could not be read, parsed or written; the message names the file and, for parse
    errors, the line and column."""

class SignalError(ImpulsoError):
    """The signal processing, factorisation or primitives fit refused its input or settings."""

class ModelError(ImpulsoError):
    """A subject or model is invalid, or a run failed; the message names the MTU, DOF and field."""

class CalibrationError(ImpulsoError):
    """A calibration could not be set up, run or resumed."""

class CeinmsError(ImpulsoError):
    """A CEINMS setup or one of its files is invalid, or its run failed."""

class Storage:
    """A storage file's contents: ``time`` (n,), ``data`` (n, columns), the column ``names`` and
    ``units``, the header's ``name``, ``in_degrees`` flag and other lines (``header``). The
    arrays are read-only. Pickles."""

    name: str
    """The first header line (e.g. "Coordinates")."""
    time: Array
    """Time, s, strictly increasing, (n,)."""
    data: Array
    """One row per sample, one column per name, (n, columns)."""
    names: List[str]
    """The column labels (time excluded)."""
    units: List[str]
    """Each column's unit: "radian", "degree", "metre", … or "unknown"."""
    in_degrees: bool
    """What the file's ``inDegrees`` said."""
    header: List[str]
    """The header's other lines, verbatim."""
    def __init__(self, time: Array, data: Array, names: Sequence[str], *, name: str = "") -> None:
        """A storage from arrays: ``time`` (n,), ``data`` (n, len(names)); angles in radians."""
    def column(self, name: str) -> Array:
        """The column named ``name``, (n,); ``KeyError`` if there is none."""

def read_storage(path: Path, *, radians: bool = True) -> Storage:
    """Reads a ``.sto``/``.mot`` file (also CSV with time first). With ``radians=True`` the
    columns an ``inDegrees=yes`` header marks as degrees are converted to radians."""

def write_storage(
    path: Path,
    time: Array,
    data: Array,
    names: Sequence[str],
    *,
    name: str = "",
    in_degrees: bool = False,
    header: Sequence[str] = (),
) -> None:
    """Writes an OpenSim version-1 storage atomically, numbers that read back exactly."""

def envelope(
    raw: Array,
    fs: float,
    *,
    band_pass: Optional[Tuple[float, float]] = (30.0, 450.0),
    low_pass: Optional[float] = 6.0,
    order: int = 4,
    remove_offset: bool = True,
    zero_lag: bool = True,
) -> Array:
    """Linear envelopes of raw EMG (SPEC §3): offset removed, Butterworth band-pass, full-wave
    rectification, Butterworth low-pass, forward and backward (scipy's ``sosfiltfilt``;
    ``zero_lag=False``: causal, ``sosfilt``). ``raw`` is (samples,) or (channels, samples)."""

class StreamingEnvelope:
    """The on-line envelope: causal band-pass, rectification, causal low-pass, one sample in
    and one out per channel (bit-identical to ``envelope(..., zero_lag=False,
    remove_offset=False)``)."""

    def __init__(
        self,
        fs: float,
        *,
        channels: int = 1,
        band_pass: Optional[Tuple[float, float]] = (30.0, 450.0),
        low_pass: float = 6.0,
        order: int = 4,
    ) -> None:
        """``channels`` independent envelopes at ``fs`` Hz."""
    def process(self, block: Array) -> Array:
        """Filters a block, (samples,) or (channels, samples); the state carries over."""
    def reset(self) -> None:
        """Back to rest."""

class Synergies:
    """A factorisation V ≈ W·H; unpacks as ``W, H, vaf = synergies(...)``."""

    W: Array
    """Weights, (groups, k), non-negative."""
    H: Array
    """Activation factors, (k, samples), each row of unit Euclidean norm."""
    vaf: float
    """Uncentred variance accounted for, 1 − ‖V − WH‖²/‖V‖²."""
    vaf_centred: float
    """Centred VAF (each group's mean removed)."""
    iterations: int
    """Iterations of the kept start."""
    converged: bool
    """Whether the kept start converged before ``max_iter``."""
    groups: List[str]
    """The row names of V."""
    curve: List[Tuple[int, float]]
    """With ``vaf=``: the VAF of every k = 1..m; else empty."""
    def __iter__(self) -> Iterator[Any]: ...

def synergies(
    v: Array,
    k: Optional[int] = None,
    *,
    vaf: Optional[float] = None,
    groups: Optional[Sequence[str]] = None,
    solver: str = "hals",
    init: str = "nndsvda",
    starts: int = 4,
    seed: int = 0,
    tol: float = 1e-6,
    stopping: str = "relative",
    max_iter: int = 1000,
) -> Synergies:
    """NMF of V (groups × samples) with ``k`` factors, or the smallest k reaching ``vaf``.
    HALS (scikit-learn's ``solver='cd'``) by default."""

class Primitives:
    """A set of excitation primitives g(t) = h·exp(−(t − b)²/(2c²)) − s (t in % of stance),
    evaluated clamped to [0, 1]; the ``primitives.json`` of ``impulso primitives``. Pickles."""

    names: List[str]
    """The primitives' names, in order."""
    params: List[Dict[str, Any]]
    """Each primitive's name, labels, h, b, c, s, r2, nrmsd, single_impulse."""
    @staticmethod
    def from_json(text: str) -> "Primitives":
        """From JSON text."""
    @staticmethod
    def load(path: Path) -> "Primitives":
        """Reads a ``primitives.json``."""
    def to_json(self) -> str:
        """The JSON text."""
    def save(self, path: Path) -> None:
        """Writes the JSON atomically."""
    def evaluate(self, percent: Array) -> Array:
        """The excitations at ``percent`` of stance (points,) → (points, primitives)."""

def fit_primitives(
    factors: Array,
    percent: Optional[Array] = None,
    *,
    names: Optional[Sequence[str]] = None,
    seed: Optional[int] = None,
    two_impulses: bool = False,
) -> Primitives:
    """Fits the paper's Gaussian (Eq. 1) to each averaged factor (k, points) over ``percent``
    of stance, by simulated annealing and a Nelder–Mead polish."""

class MtuGeometry:
    """MTU lengths and moment arms (r = −∂l/∂q), m, along a motion."""

    time: Array
    """Time of each frame, s, (frames,)."""
    lengths: Array
    """MTU lengths, m, (frames, muscles)."""
    moment_arms: Array
    """Moment arms, m, (frames, muscles, coordinates)."""
    muscles: List[str]
    """The muscles, in column order."""
    coordinates: List[str]
    """The coordinates of the moment arms."""
    notes: List[str]
    """What the reader noted about the model and the motion."""

def mtu_geometry(
    model: Path,
    motion: SeriesLike,
    *,
    muscles: Optional[Sequence[str]] = None,
    about: Optional[Sequence[str]] = None,
) -> MtuGeometry:
    """MTU lengths and moment arms of an ``.osim`` model along ``motion`` (coordinates by
    name, the others at their defaults), as OpenSim 4.6 computes them."""

class Subject:
    """A subject: DOFs, MTUs with their parameters, strength groups, delay, tendon model, force
    curves and MTU kinematics (B-splines). Pickles as its JSON; ``==`` compares the JSON."""

    name: str
    """The name."""
    dofs: List[str]
    """The DOFs whose moments are computed."""
    mtus: List[str]
    """The MTU names, in output order."""
    tendon: str
    """"rigid" or "elastic"."""
    electromechanical_delay: float
    """The electromechanical delay, s."""
    has_kinematics: bool
    """True when the subject has MTU kinematics (B-splines)."""
    @staticmethod
    def from_osim(
        path: Path,
        *,
        name: Optional[str] = None,
        dofs: Optional[Sequence[str]] = None,
        muscles: Optional[Sequence[str]] = None,
        curves: str = "model",
        tendon: str = "elastic",
        delay: float = 0.01,
    ) -> "Subject":
        """A subject from an OpenSim model, kinematics fitted from the exact paths
        (``impulso subject new``); ``curves``: "model", "ceinms", "thelen2003", "millard2012"."""
    @staticmethod
    def from_ceinms(
        path: Path,
        *,
        kinematics: Optional[Sequence[Path]] = None,
        tendon: str = "elastic",
        delay: Optional[float] = None,
    ) -> "Subject":
        """A subject from a CEINMS(-RT) subject XML; ``kinematics`` a kinematics JSON or the
        CEINMS-RT ``*.bin`` coefficient files."""
    @staticmethod
    def from_json(text: str) -> "Subject":
        """From the JSON text of a subject file."""
    @staticmethod
    def load(path: Path) -> "Subject":
        """Reads a subject file (JSON)."""
    def to_json(self) -> str:
        """The JSON text."""
    def save(self, path: Path) -> None:
        """Writes the subject file atomically."""
    def with_tendon(self, tendon: str) -> "Subject":
        """A copy with another tendon model ("rigid" or "elastic")."""

class Trial:
    """A recorded trial: angles (radians), optional moments (N·m), EMG envelopes and ground
    reactions, and the stances as (foot strike, foot off) pairs, s. Pickles."""

    name: str
    """The name."""
    angles: Storage
    """Joint angles, radians."""
    moments: Optional[Storage]
    """Inverse-dynamics moments, N·m, or None."""
    emg: Optional[Storage]
    """EMG envelopes, or None."""
    grf: Optional[Storage]
    """Ground reactions, or None."""
    stances: List[Tuple[float, float]]
    """The stances, (foot strike, foot off) in s."""
    def __init__(
        self,
        name: str,
        angles: Storage,
        *,
        moments: Optional[Storage] = None,
        emg: Optional[Storage] = None,
        grf: Optional[Storage] = None,
        stances: Optional[Sequence[Tuple[float, float]]] = None,
        vertical_force: str = "ground_force_vy",
    ) -> None:
        """A trial from storages; the stances given, or found in ``grf``'s vertical force."""

def load_trial(folder: Path, *, name: Optional[str] = None) -> Trial:
    """Reads a trial folder in the CEINMS-RT layout (ik.sto, id.sto, emgFilt.sto, XLD.mot)."""

class RunOutput:
    """A run's results: ``time`` (frames,), ``moments`` (frames, DOFs), N·m, and one
    (frames, MTUs) array per quantity, also as attributes (``out.force``). ``time`` is the run's
    own buffer, handed to numpy without a copy; ``moments`` and each quantity are made on first
    read, one copy of their columns (one per DOF or MTU) into a Fortran-ordered array (each
    column contiguous), and the same array object at every later read. Not pickled: send
    ``time``, ``moments`` and ``quantities`` instead."""

    time: Array
    """Time of each frame, s (the run's own buffer: ``time.flags.owndata`` is false)."""
    moments: Array
    """Joint moments, N·m, (frames, DOFs), made on first read."""
    mtu_names: List[str]
    """The MTU names (columns of the per-MTU arrays)."""
    dof_names: List[str]
    """The DOF names (columns of ``moments``)."""
    quantities: Dict[str, Array]
    """excitation, activation, mtu_length, fiber_length, norm_fiber_length, fiber_velocity,
    norm_fiber_velocity, pennation_angle, tendon_strain, force (SI units): a new dict of the
    (frames, MTUs) arrays, each made on its first read and then kept."""
    excitation: Array
    activation: Array
    mtu_length: Array
    fiber_length: Array
    norm_fiber_length: Array
    fiber_velocity: Array
    norm_fiber_velocity: Array
    pennation_angle: Array
    tendon_strain: Array
    force: Array

class Model:
    """A subject's model: ``run`` simulates whole trials, ``step`` one frame at ``rate`` Hz."""

    mtu_names: List[str]
    """The MTU names, in output order."""
    dof_names: List[str]
    """The DOFs of the moments."""
    angle_dofs: List[str]
    """The DOFs of the angles ``step`` takes, in order (needs ``rate=``)."""
    def __init__(self, subject: Subject, *, rate: Optional[float] = None, options: str = "default") -> None:
        """``options``: "default", "ceinms_offline" or "ceinms_online"."""
    def run(
        self,
        ik: Union[Trial, SeriesLike],
        *,
        emg: Optional[SeriesLike] = None,
        emg_mapping: Optional[Json] = None,
        primitives: Optional[Primitives] = None,
        mapping: Optional[Json] = None,
        stances: Optional[Sequence[Tuple[float, float]]] = None,
        outside_stance: str = "hold",
    ) -> RunOutput:
        """Runs the model open loop over a trial, driven by EMG envelopes or by primitives
        stretched to each stance; the GIL is released."""
    def step(self, angles: Array, excitations: Array) -> Dict[str, Array]:
        """One frame: angles (one per ``angle_dofs``) and excitations (one per MTU) → a dict of
        (MTUs,) arrays per quantity and "moments" (DOFs,)."""
    delay_samples: int
    """The electromechanical delay in frames at ``rate`` (0 without ``rate=``)."""
    def preload(self, excitations: Array) -> None:
        """Feeds one frame of excitations into the delay lines without advancing (call it
        ``delay_samples`` times before the first ``step``)."""
    def reset(self) -> None:
        """Back to rest (activation filters, delay lines, fibre states)."""

class CalibrationResult:
    """What a calibration gives; also the ``result`` of the exception that stopped one."""

    subject: Subject
    """The calibrated subject (the best point found)."""
    initial_value: float
    """The objective at the subject's initial parameters."""
    best_value: float
    """The objective at the best point."""
    status: str
    """"Converged", "BudgetExhausted" or "Stopped"."""
    evaluations: int
    """Evaluations, all chains together."""
    trials: List[str]
    """The calibration windows, ``<trial>#<stance>`` or ``<trial>``."""
    checkpoint: str
    """The last checkpoint (JSON text)."""

def calibrate(
    subject: Subject,
    trials: Sequence[Trial],
    *,
    dofs: Optional[Sequence[str]] = None,
    parameters: Optional[Json] = None,
    emg_mapping: Optional[Json] = None,
    primitives: Optional[Primitives] = None,
    mapping: Optional[Json] = None,
    outside_stance: str = "hold",
    stances: Optional[Sequence[int]] = None,
    lead_in: float = 0.3,
    settings: Optional[Json] = None,
    max_evaluations: Optional[int] = None,
    seed: Optional[int] = None,
    chains: Optional[int] = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
    checkpoint: Optional[Path] = None,
    checkpoint_every: float = 5.0,
    resume: Optional[Path] = None,
) -> CalibrationResult:
    """Calibrates ``subject`` on stances of ``trials`` by simulated annealing (``impulso
    calibrate``). A raising ``progress`` or Ctrl-C stops cleanly; the exception raised
    (``KeyboardInterrupt`` for Ctrl-C) carries the best result so far as ``result``."""

def ceinms_run(setup: Path, *, output: Optional[Path] = None) -> Dict[str, Storage]:
    """Runs a CEINMS 0.9 execution setup; CEINMS's outputs by file stem."""
