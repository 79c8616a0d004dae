"""csea: C-SEA against SEA jumping actuators (Sun & Zhou, TAROS 2024), from Python.

The engine is the project's Rust crates (the native module ``csea._csea``); nothing here computes
physics. Tables come back as :class:`polars.DataFrame` through the Arrow C stream interface, with
the same columns, types and order as the parquet files the ``csea`` command line writes.

Units are SI throughout: kg, m, s, N, N·s/m. Parameters are keyword arguments with the names of
docs/model.md and of ``csea stroke --set`` (``m2``, ``km``, ``spring_k``, ...; see :func:`parameters`).

Errors: bad input (a parameter, a sweep file, a fit request) raises :class:`ValueError` with the
message the CLI prints, and a damaged results file (a page that fails its CRC-32, a page header,
the footer or the stored sweep file not as written, a file cut short) its subclass
:class:`CorruptFileError` (naming where); a file that cannot be read or written raises :class:`OSError` (e.g.
:class:`FileNotFoundError`); anything else :class:`RuntimeError`. Ctrl-C interrupts a sweep
between chunks with :class:`KeyboardInterrupt`.
"""

from __future__ import annotations

import json
import numbers
import os
from collections.abc import Mapping, Sequence
from typing import Any, Optional, Tuple, Union

import polars as pl

from . import _csea

__version__: str = _csea.__version__
CorruptFileError = _csea.CorruptFileError
__all__ = [
    "CorruptFileError",
    "outcomes",
    "stroke",
    "trace",
    "sweep",
    "read",
    "metadata",
    "units",
    "fit",
    "optimize",
    "codesign",
    "breakeven",
    "verify",
    "parameters",
    "sensitivity",
    "map",
]

def __dir__() -> list:
    """The package's API (its functions, exception and constants), not the modules it uses."""
    return sorted([*__all__, "CHUNK_DESIGNS", "GR_BOX", "__version__"])


#: Designs per row group of a results file (and per batch of a returned frame).
CHUNK_DESIGNS: int = _csea.CHUNK_DESIGNS
#: The default box [-] of every gear ratio of a knots profile in :func:`optimize`.
GR_BOX: Tuple[float, float] = tuple(_csea.GR_BOX)


class _ArrowStream:
    """One Arrow C stream (a PyCapsule), offered once through ``__arrow_c_stream__``."""

    __slots__ = ("_capsule",)

    def __init__(self, capsule: Any) -> None:
        self._capsule = capsule

    def __arrow_c_stream__(self, requested_schema: Any = None) -> Any:
        capsule, self._capsule = self._capsule, None
        if capsule is None:
            raise RuntimeError("csea: this Arrow stream was already consumed")
        return capsule


def _frame(capsule: Any) -> pl.DataFrame:
    return pl.DataFrame(_ArrowStream(capsule))


def _value(name: str, value: Any) -> str:
    """A keyword argument as the text of ``--set NAME=VALUE``."""
    if isinstance(value, bool):
        raise ValueError(f"parameter `{name}` = {value!r} is not allowed: it must be a number or a name")
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    if isinstance(value, str):
        return value
    raise ValueError(
        f"parameter `{name}` = {value!r} is not allowed: it must be a number or a name, "
        f"not a {type(value).__name__}"
    )


def _assignments(params: Mapping[str, Any]) -> list:
    return [f"{k}={_value(k, v)}" for k, v in params.items()]


def outcomes() -> pl.DataFrame:
    """Every outcome column of a stroke (the results files' and :func:`stroke`'s names): its
    name, unit and meaning, from the engine's one declaration of them."""
    rows = _csea.outcomes()
    names = ["name", "unit", "meaning"]
    return pl.DataFrame([dict(zip(names, r)) for r in rows], schema=names, orient="row")


def parameters() -> pl.DataFrame:
    """Every parameter: its name, unit, meaning, default (docs/model.md) and allowed values."""
    rows = _csea.parameters()
    names = ["name", "unit", "meaning", "default", "allowed"]
    return pl.DataFrame([dict(zip(names, r)) for r in rows], schema=names, orient="row")


def _is_array(value: Any) -> bool:
    """Whether a parameter's value is many values (a numpy array, a polars or pandas series, a
    list or tuple), not one number or name."""
    if isinstance(value, (str, bytes, numbers.Number)):
        return False
    return isinstance(value, (list, tuple)) or hasattr(value, "__array__") or isinstance(value, pl.Series)


def stroke(transmission: Any = "cvt", **params: Any) -> Union[dict, pl.DataFrame]:
    """Simulates one stroke and returns its outcome, as ``csea stroke --json`` prints it.

    ``transmission`` is ``"cvt"`` (C-SEA) or ``"sea"``; ``params`` are any parameters by name,
    in SI units (e.g. ``m2=0.01`` kg, ``km=2.0`` N·s/m). The dict holds every parameter (the CVT's
    ``None`` for an SEA), then ``status``, ``steps``, every outcome of :func:`outcomes` (``v_max``
    [m/s], ``apex_height`` [m], …; ``None`` without lift-off) and ``rhs_evals``. A parameter out
    of range raises :class:`ValueError` naming it.

    **Many strokes at once.** Where some parameters are arrays (numpy arrays, series, lists) of
    one length, broadcast with the scalar ones, the strokes run as one designs sweep (every core,
    the SIMD kernel) and come back as a frame, one row per element in order, with the columns of a
    results file (``m2=np.linspace(0.001, 0.1, 50)`` gives 50 rows; each row is the dict the
    scalar call gives, to the bit).
    """
    if not _is_array(transmission) and not any(_is_array(v) for v in params.values()):
        return _csea.stroke([f"transmission={transmission}", *_assignments(params)])
    everything = {"transmission": transmission, **params}
    arrays = {k: list(v.tolist() if hasattr(v, "tolist") else v) for k, v in everything.items() if _is_array(v)}
    lengths = {len(v) for v in arrays.values()}
    if len(lengths) != 1:
        shown = ", ".join(f"{k}: {len(v)}" for k, v in arrays.items())
        raise ValueError(f"stroke: the array parameters must have one length ({shown})")
    if 0 in lengths:
        raise ValueError("stroke: the array parameters are empty")
    base = {k: v for k, v in everything.items() if k not in arrays}
    designs = pl.DataFrame({k: v for k, v in arrays.items()}, strict=False)
    spec = {"name": "stroke", "base": {k: v for k, v in base.items()}}
    return sweep(spec, designs=designs)


def trace(transmission: str = "cvt", **params: Any) -> pl.DataFrame:
    """Every state of one Euler stroke, as ``csea trace`` writes it: a frame with columns ``t`` [s],
    the actuator and body states [m, m/s], the forces [N] and the gear ratio [-].
    """
    return _frame(_csea.trace([f"transmission={transmission}", *_assignments(params)]))


def _spec_source(spec: Any) -> Tuple[Optional[str], str]:
    """(text, file): the sweep's TOML text and the name its errors give, or (None, path)."""
    if isinstance(spec, Mapping):
        return _csea.toml_of_json(json.dumps(spec)), "<dict>"
    if isinstance(spec, os.PathLike):
        return None, os.fspath(spec)
    if isinstance(spec, str):
        if "\n" not in spec and not os.path.exists(spec):
            # A shipped sweep file by name (`"fig5"`, `"sweeps/fig5.toml"`) from any directory.
            shipped = _csea.shipped(spec)
            if shipped is not None:
                return shipped[1], shipped[0]
        if "\n" not in spec and (spec.endswith(".toml") or os.path.exists(spec)):
            return None, spec
        return spec, "<sweep text>"
    raise TypeError(f"spec: sweep-file text, a path or a dict, not {type(spec).__name__}")


def sweep(
    spec: Union[str, "os.PathLike[str]", Mapping[str, Any], None] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    out: Union[str, "os.PathLike[str]", None] = None,
    resume: bool = False,
    force: bool = False,
    designs: Any = None,
) -> pl.DataFrame:
    """Runs a grid, sampled or designs-table sweep and returns its results table.

    ``spec`` is a sweep file's TOML text, the path of a sweep file, a shipped sweep file by name
    (``"fig5"`` or ``"sweeps/fig5.toml"``, from any directory: the copies compiled into the
    package), or a dict of the same structure (``{"name": ..., "base": {...}, "axes": {...}}``;
    see docs/sweeps.md).
    ``designs``: a polars (or pandas) frame whose rows are designs and whose columns are
    parameter names (SI units; ``transmission`` as text); the other parameters come from
    ``spec``'s ``[base]`` (``spec`` may then be left out), and its ``[axes]`` cross the rows
    (docs/sensitivity.md). The
    frame has the columns, types and order of the parquet file ``csea sweep`` writes: ``design``,
    the axes, the outcomes (``v_max`` [m/s], ``t_liftoff`` [s], ``height`` [m],
    ``peak_output_force`` [N], ``peak_actuator_velocity`` [m/s], ``v_liftoff`` [m/s],
    ``height_liftoff`` [m], ``x_liftoff`` [m], ``steps``, ``status``, ``rhs_evals``), then every
    other parameter.

    ``threads``: worker threads (default: all cores). ``progress``: report progress on standard
    error. ``out``: also write the parquet file there, exactly as ``csea sweep --out`` does, with
    checkpoints: an interrupted run continues with ``resume=True`` (from here or from the CLI);
    ``force=True`` replaces an existing file.

    The GIL is released while the designs are computed; Ctrl-C stops the run between chunks
    of designs and raises :class:`KeyboardInterrupt` (with ``out``, finished chunks stay as
    checkpoints).
    """
    text, file = (None, None) if spec is None else _spec_source(spec)
    if spec is None and designs is None:
        raise TypeError("sweep: give spec, designs, or both")
    stream = None
    if designs is not None:
        frame = designs if isinstance(designs, pl.DataFrame) else pl.from_pandas(designs)
        stream = frame.__arrow_c_stream__()
    target = None if out is None else os.fspath(out)
    try:
        capsule = _csea.sweep(text, file, threads, progress, target, resume, force, stream)
    except KeyboardInterrupt:
        hint = (
            f"; finished chunks are kept as checkpoints beside {target}: continue with resume=True"
            if target is not None
            else ""
        )
        raise KeyboardInterrupt(f"csea.sweep interrupted{hint}") from None
    return _frame(capsule)


def read(path: Union[str, "os.PathLike[str]"]) -> pl.DataFrame:
    """A results file (or any parquet table csea wrote) as a frame; its provenance (the sweep
    file, its SHA-256, the engine and commit) is :func:`metadata`.
    """
    return _frame(_csea.read(os.fspath(path)))


def metadata(path: Union[str, "os.PathLike[str]"]) -> dict:
    """The provenance of a results file as a dict of its parquet key-value metadata:
    ``csea.spec`` (the sweep file's text), ``csea.spec_sha256``, ``csea.engine_version``,
    ``csea.git_commit``, ``csea.designs``, ``csea.axes`` and the others of docs/formats.md.
    """
    return dict(_csea.metadata(os.fspath(path)))


def units(path: Union[str, "os.PathLike[str]"]) -> dict:
    """Each column's SI unit (``{"v_max": "m/s", "km": "N·s/m", ...}``), as a results file stores
    it in its parquet field metadata (key ``unit``; ``–`` for a dimensionless number; ids and
    choices carry none). pyarrow shows the same: ``pq.read_schema(path).field("v_max").metadata``.
    """
    return dict(_csea.units(os.fspath(path)))


def verify(path: Union[str, "os.PathLike[str]"], resimulate: Union[int, str] = 1000) -> dict:
    """Checks a results file (or shard directory) against its own provenance, as ``csea verify
    --json`` reports it (a dict): the row count, every design id, the layout, and ``resimulate``
    designs (spread over the file, first and last included; ``"all"`` for every one) simulated
    again and compared bit for bit. ``ok`` says whether all holds; ``differences`` lists each
    stored outcome that differs (design, column, stored, computed).
    """
    return _csea.verify(os.fspath(path), str(resimulate))


def fit(
    path_or_frame: Union[str, "os.PathLike[str]", pl.DataFrame],
    x: str = "km",
    y: str = "m2",
    compare: Union[Tuple[str, str, str], str] = ("transmission", "cvt", "sea"),
    exact: bool = False,
    model: str = "poly23",
    z: str = "apex_height",
) -> dict:
    """Surfaces of outcome ``z`` (``apex_height`` [m], the jump's highest point, the default;
    ``v_max`` [m/s], the paper's Fig. 5 and its verdict; ``v_liftoff`` [m/s]; any outcome) over axes ``x`` and ``y`` and where ``compare``'s A beats B, as ``csea fit --json``
    reports them (a dict).

    ``path_or_frame``: a results file, a shard directory, or a whole results frame (as
    :func:`sweep` or :func:`read` return it: every row, in design order). ``y = "log10_m2"``
    fits against log10 of the axis. ``compare``: ``(axis, A, B)`` or ``"axis=A,B"``.
    ``exact``: refine the crossover on the simulator (adaptive integrator, a root per grid edge).
    ``model``: the surface, ``polyIJ`` (MATLAB's names).
    """
    if not isinstance(compare, str):
        compare = tuple(str(v) for v in compare)
    if hasattr(path_or_frame, "__arrow_c_stream__") and not isinstance(path_or_frame, (str, os.PathLike)):
        capsule = path_or_frame.__arrow_c_stream__()
        return _csea.fit(None, capsule, x, y, z, compare, model, exact)
    return _csea.fit(os.fspath(path_or_frame), None, x, y, z, compare, model, exact)


def codesign(
    vary: Mapping[str, Optional[tuple[float, float]]],
    *,
    maximize: Optional[str] = None,
    minimize: Optional[str] = None,
    bounds: Sequence[tuple[str, str, float]] = (),
    sweep: Union[str, "os.PathLike[str]", None] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
    resume: bool = False,
    force: bool = False,
    threads: Optional[int] = None,
    **params: Any,
) -> Any:
    """The best values of several parameters of one design together, as ``csea optimize --vary …
    --json`` reports them (a dict).

    ``vary`` maps each numeric parameter to its box ``(lo, hi)`` in its SI unit, or to ``None``
    for 1/4 to 4 times its base value. The objective is ``maximize`` or ``minimize`` (any outcome;
    ``apex_height`` maximised by default); ``bounds`` are ``(outcome, "<=" or ">=", value)``, e.g.
    ``[("peak_output_force", "<=", 20.0)]``. ``params`` set the rest of the design (either
    transmission; the adaptive integrator unless ``integrator`` is given). The report names every
    value that sits on its box (``limited_by``) and the outcomes of the best design.

    ``sweep``: a sweep file (a path, or a shipped one by name): the co-design of every design of
    its grid, as ``csea optimize --vary … --sweep``, written to ``out`` (default
    ``results/NAME.optimize.parquet``) with checkpoints (``resume=True`` continues an interrupted
    run, from here or the CLI; ``force=True`` replaces the file) and returned as a frame; the
    designs are the file's (``params`` are refused), each box from its base value.
    """
    if maximize is not None and minimize is not None:
        raise ValueError("give maximize or minimize, not both")
    objective = minimize if minimize is not None else (maximize or "apex_height")
    spec_path = None if sweep is None else os.fspath(sweep)
    result = _csea.codesign(
        _assignments(params),
        [(name, None if box is None else (float(box[0]), float(box[1]))) for name, box in vary.items()],
        objective,
        minimize is not None,
        [(o, op, float(v)) for o, op, v in bounds],
        None if spec_path is None else (spec_path, None if out is None else os.fspath(out), resume, force, threads),
    )
    return read(result) if sweep is not None else result


def breakeven(
    param: str,
    range: tuple[float, float],
    *,
    compare: str = "transmission=cvt,sea",
    z: str = "apex_height",
    tol: Optional[float] = None,
    **params: Any,
) -> dict:
    """Where the verdict flips, as ``csea breakeven --json`` reports it (a dict): the value of the
    numeric parameter ``param`` within ``range`` (its SI unit) at which the two variants of
    ``compare`` (``"AXIS=A,B"``) tie on outcome ``z``, with its bracket and both variants' outcomes
    there. ``params`` set the rest of the design (the adaptive integrator unless ``integrator`` is
    given). A range whose ends give Δ = z(A) − z(B) of one sign, a non-numeric ``param`` or an
    outcome null at an end raise ``ValueError`` naming the cause.
    """
    axis, sep, values = compare.partition("=")
    a, sep2, b = values.partition(",")
    if not (sep and sep2 and axis and a and b):
        raise ValueError(f"compare = {compare!r}: expected AXIS=A,B (e.g. transmission=cvt,sea)")
    return _csea.breakeven(
        _assignments(params), param, (float(range[0]), float(range[1])), (axis, a, b), z, tol
    )


def optimize(
    objective: str = "max-height",
    *,
    sweep: Union[str, "os.PathLike[str]", None] = None,
    pareto: Optional[int] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
    resume: bool = False,
    force: bool = False,
    threads: Optional[int] = None,
    min_v: Optional[float] = None,
    max_force: Optional[float] = None,
    equal_stroke: bool = False,
    profile: str = "linear",
    knots: int = 5,
    full_travel: bool = False,
    g0_min: float = 0.5,
    g0_max: float = 4.0,
    r_min: float = -10.0,
    r_max: Optional[float] = None,
    gr_min: Optional[float] = None,
    gr_max: Optional[float] = None,
    **params: Any,
) -> dict:
    """The best CVT for one design, as ``csea optimize --json`` reports it (a dict).

    ``objective``: ``"max-height"`` (highest apex x_liftoff + v_liftoff²/(2g) [m], the default),
    ``"max-takeoff-velocity"`` (largest v_liftoff [m/s]), ``"max-v"`` (largest v_max) or ``"min-peak-force"`` (least peak output force [N] with
    v_liftoff ≥ ``min_v`` [m/s]); ``max_force`` [N] limits the peak output force. The report has
    ``v_liftoff``, ``x_liftoff``, ``v_max``, ``peak_output_force`` and ``euler_check`` (the
    optimum's v_liftoff by Euler at dt = 1e-4 s and 1e-5 s beside the adaptive value). ``profile="linear"`` searches G0 [-] in
    [``g0_min``, ``g0_max``] and R [1/m] in [``r_min``, ``r_max``] (default: just below
    g0²/(2·stroke)), optionally with ``equal_stroke``; ``profile="knots"`` searches ``knots``
    gear ratios [-] in [``gr_min``, ``gr_max``] (default :data:`GR_BOX`), optionally with
    ``full_travel``. ``params`` set the rest of the design (its g0 and r are what is searched).

    ``sweep``: a sweep file (a path, or a shipped one by name): the best CVT of every design of
    its grid, as ``csea optimize --sweep``, written to ``out`` (default
    ``results/NAME.optimize.parquet``) with checkpoints (``resume=True`` continues an interrupted
    run, from here or the CLI; ``force=True`` replaces the file) and returned as a frame.
    ``pareto``: the front of ``pareto`` points of take-off velocity against peak output force, as
    ``csea optimize --pareto N --json`` reports it (a dict); with ``out`` (a path stem) also its
    CSV and figure (``STEM.csv``, ``STEM.png``, ``STEM.svg``). ``threads``: for both.
    """
    # A path, or a shipped file's name (the native module finds its compiled copy).
    spec_path = None if sweep is None else os.fspath(sweep)
    result = _csea.optimize(
        _assignments(params),
        objective,
        min_v,
        max_force,
        equal_stroke,
        full_travel,
        profile,
        knots,
        (g0_min, g0_max),
        (r_min, r_max),
        (gr_min, gr_max),
        pareto,
        spec_path,
        None if out is None else os.fspath(out),
        resume,
        force,
        threads,
    )
    return read(result) if sweep is not None else result


def sensitivity(
    path: Union[str, "os.PathLike[str]"],
    z: str = "apex_height",
    compare: Optional[str] = None,
    bootstrap: int = 100,
    level: float = 0.95,
    seed: int = 0,
    no_lift_off: str = "refuse",
    saltelli: Optional[int] = None,
    params: Sequence[str] = (),
    second_order: bool = False,
    out: Union[str, "os.PathLike[str]", None] = None,
    force: bool = False,
) -> dict:
    """Sobol' indices of a sampled sweep's outcome ``z``, as ``csea sensitivity --json`` reports
    them (a dict; docs/sensitivity.md): first-order and total indices with bootstrap confidence
    intervals (``bootstrap`` resamples at ``level``, seeded by ``seed``), per transmission, and
    with ``compare`` (``"AXIS=A,B"``) of Δ = z(A) − z(B). ``no_lift_off``: ``"refuse"`` (the
    default), ``"zero"`` or ``"drop"``. A file without its own ``[sample]`` states its layout:
    ``saltelli`` base points of ``params``, ``second_order``. ``out``: a directory to write the
    chart ``sensitivity.{png,svg}`` into (``force=True`` replaces it).
    """
    layout = None if saltelli is None else (saltelli, list(params), second_order)
    target = None if out is None else os.fspath(out)
    return _csea.sensitivity(
        os.fspath(path), z, compare, bootstrap, level, seed, no_lift_off, layout, target, force
    )


def map(
    path: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    x: str = "km",
    y: str = "m2",
    z: str = "apex_height",
    compare: Optional[str] = None,
    by: Optional[str] = None,
    at: Union[Mapping[str, Any], Sequence[str]] = (),
    scale: str = "shared",
    force: bool = False,
) -> list:
    """The contour maps of ``csea map`` (docs/analysis.md) written into the directory ``out``: any
    outcome ``z`` over axes ``x`` × ``y``, one panel per slice of the other axes (or, with
    ``compare`` ``"AXIS=A,B"``, Δ with the crossover, and the crossover family by ``by``); ``at``
    (``{"stroke": 0.15}`` or ``["stroke=0.15"]``) keeps only those slices; ``scale`` is
    ``"shared"`` or ``"per-panel"``. Returns the paths written (``force=True`` replaces them).
    """
    at = [f"{k}={_value(k, v)}" for k, v in at.items()] if isinstance(at, Mapping) else list(at)
    return _csea.map(os.fspath(path), x, y, z, compare, by, at, scale, os.fspath(out), force)
