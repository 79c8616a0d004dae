"""What a results file says of its columns, read by pyarrow (an independent reader): each column's
unit in its field metadata, and the CVT's parameters null on SEA rows (unless they are axes).

pyarrow is installed by `.ci/run` and by the README's Python test command; where it is missing
these tests skip, unless $CSEA_REQUIRE_CLI is set (then they fail).
"""

import os

import pytest

import csea

if os.environ.get("CSEA_REQUIRE_CLI"):
    import pyarrow.parquet as pq
else:
    pq = pytest.importorskip("pyarrow.parquet")

SPEC = """
name = "columns"
[base]
horizon = 0.3
g0 = 2.5
[axes]
km = { values = [0.5, 2.0] }
transmission = { values = ["cvt", "sea"] }
"""

# The units as the README's parameter and outputs tables print them (written out here, not read
# from the package).
README_UNITS = {
    "km": "N·s/m",
    "m2": "kg",
    "spring_k": "N/m",
    "stall_force": "N",
    "r": "1/m",
    "g0": "–",
    "gravity": "m/s²",
    "horizon": "s",
    "v_max": "m/s",
    "v_liftoff": "m/s",
    "t_liftoff": "s",
    "height": "m",
    "x_liftoff": "m",
    "peak_output_force": "N",
}


def written(tmp_path):
    out = tmp_path / "columns.parquet"
    csea.sweep(SPEC, out=out)
    return out


def test_pyarrow_reads_each_columns_unit_from_the_field_metadata(tmp_path):
    out = written(tmp_path)
    schema = pq.read_schema(out)
    units = {
        f.name: f.metadata[b"unit"].decode()
        for f in schema
        if f.metadata and b"unit" in f.metadata
    }
    for name, unit in README_UNITS.items():
        assert units.get(name) == unit, name
    for name in ("design", "transmission", "status", "profile", "contact", "integrator"):
        assert name not in units, f"{name} has no unit"
    # The package's own reader gives the same, and the outcomes table agrees.
    assert csea.units(out) == units
    for row in csea.outcomes().iter_rows(named=True):
        assert units.get(row["name"]) == (row["unit"] or None), row["name"]


def test_sea_rows_hold_no_cvt_parameters(tmp_path):
    out = written(tmp_path)
    rows = pq.read_table(out).to_pylist()
    assert len(rows) == 4
    for row in rows:
        cvt_only = [row[c] for c in ("g0", "r", "profile", "knots", "gr_0", "gr_7")]
        if row["transmission"] == "sea":
            assert cvt_only == [None] * 6, row
        else:
            assert row["g0"] == 2.5 and row["r"] == 9.9 and row["profile"] == "linear", row
        assert row["body_mass"] == 0.1 and row["v_max"] is not None, row
