"""Type hints of the csea package (the implementation and full docstrings: __init__.py).

Units are SI: kg, m, s, N, N·s/m. Parameters (``**params``) are the names of docs/model.md, as
``csea stroke --set NAME=VALUE`` takes them: numbers for numeric parameters, names (``"cvt"``,
``"adaptive"``, ``"knots"``) for the others.
"""

import os
from collections.abc import Mapping, Sequence
from typing import Any, Optional, Tuple, Union

import polars as pl

__version__: str
CHUNK_DESIGNS: int
GR_BOX: Tuple[float, float]

class CorruptFileError(ValueError):
    """A results file whose page, page header, footer or stored sweep file is not what was
    written (or a file cut short): refused, never read into a wrong number; the message names
    where."""

_Path = Union[str, "os.PathLike[str]"]
_Param = Union[float, int, str]

def outcomes() -> pl.DataFrame:
    """Every outcome column of a stroke: name, unit, meaning."""

def parameters() -> pl.DataFrame:
    """Every parameter: name, unit, meaning, default (docs/model.md), allowed values."""

def stroke(transmission: Any = "cvt", **params: Any) -> Union[dict[str, Any], pl.DataFrame]:
    """One stroke's outcome as ``csea stroke --json``: the parameters (the CVT's None for an SEA),
    ``status``, ``steps``, every outcome (None without lift-off), ``rhs_evals``. Where some
    parameters are arrays of one length: every stroke, as a frame with a results file's columns."""

def trace(transmission: str = "cvt", **params: _Param) -> pl.DataFrame:
    """Every state of one Euler stroke (``time`` [s], ``x_u``, ``v_u``, ``x_in``, ``x_out`` [m,
    m/s], ``v_body``, ``a_body`` [m/s, m/s²], ``F_in``, ``F_out``, ``F_act`` [N], ``Gr`` [-])."""

def sweep(
    spec: Union[str, "os.PathLike[str]", Mapping[str, Any], None] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    out: Optional[_Path] = None,
    resume: bool = False,
    force: bool = False,
    designs: Any = None,
) -> pl.DataFrame:
    """A sweep's results table (the columns, types and order of ``csea sweep``'s parquet file);
    ``spec`` is sweep-file text, a path, a shipped file's name (``"fig5"``) or a dict;
    ``designs`` a frame of designs (one per row); ``out`` also writes the file (resumable with
    ``resume=True``, from here or the CLI)."""

def read(path: _Path) -> pl.DataFrame:
    """A results file (or any parquet table csea wrote) as a frame."""

def verify(path: _Path, resimulate: Union[int, str] = 1000) -> dict[str, Any]:
    """``csea verify --json`` of a results file or shard directory: every page's CRC-32, the row
    count, every design id, and ``resimulate`` designs (or ``"all"``) simulated again and
    compared bit for bit; ``ok`` says whether all holds."""

def metadata(path: _Path) -> dict[str, str]:
    """A results file's provenance: its parquet key-value metadata (``csea.spec``, ...)."""

def units(path: _Path) -> dict[str, str]:
    """Each column's SI unit (``{"v_max": "m/s", ...}``), from the file's field metadata."""

def fit(
    path_or_frame: Union[_Path, pl.DataFrame],
    x: str = "km",
    y: str = "m2",
    compare: Union[Tuple[str, str, str], str] = ("transmission", "cvt", "sea"),
    exact: bool = False,
    model: str = "poly23",
    z: str = "apex_height",
) -> dict[str, Any]:
    """``csea fit --json`` of a results file, shard directory or whole results frame, comparing
    outcome ``z``."""

def codesign(
    vary: Mapping[str, Optional[tuple[float, float]]],
    *,
    maximize: Optional[str] = None,
    minimize: Optional[str] = None,
    bounds: Sequence[tuple[str, str, float]] = (),
    sweep: Optional[_Path] = None,
    out: Optional[_Path] = None,
    resume: bool = False,
    force: bool = False,
    threads: Optional[int] = None,
    **params: _Param,
) -> Any:
    """``csea optimize --vary … --json`` for one design (a dict), or with ``sweep`` every design
    of a sweep file co-designed (a frame)."""

def breakeven(
    param: str,
    range: tuple[float, float],
    *,
    compare: str = "transmission=cvt,sea",
    z: str = "apex_height",
    tol: Optional[float] = None,
    **params: _Param,
) -> dict[str, Any]:
    """``csea breakeven --json``: where two variants of one design tie on an outcome."""

def optimize(
    objective: str = "max-height",
    *,
    sweep: Optional[_Path] = None,
    pareto: Optional[int] = None,
    out: Optional[_Path] = None,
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
    **params: _Param,
) -> dict[str, Any]:
    """``csea optimize --json`` for one design: the best line (G0 [-], R [1/m]) or the best
    shape of ``knots`` gear ratios [-]; with ``sweep`` the map of every design (a frame, written
    to ``out``), with ``pareto`` the front (a report; its files at ``out``, a stem)."""

def sensitivity(
    path: _Path,
    z: str = "apex_height",
    compare: Optional[str] = None,
    bootstrap: int = 100,
    level: float = 0.95,
    seed: int = 0,
    no_lift_off: str = "refuse",
    saltelli: Optional[int] = None,
    params: Sequence[str] = (),
    second_order: bool = False,
    out: Optional[_Path] = None,
    force: bool = False,
) -> dict[str, Any]:
    """``csea sensitivity --json`` of a sampled results file: Sobol' indices of ``z``."""

def map(
    path: _Path,
    out: _Path,
    x: str = "km",
    y: str = "m2",
    z: str = "apex_height",
    compare: Optional[str] = None,
    by: Optional[str] = None,
    at: Union[Mapping[str, Any], Sequence[str]] = (),
    scale: str = "shared",
    force: bool = False,
) -> list[str]:
    """``csea map`` of a results file into the directory ``out``: the paths written."""
