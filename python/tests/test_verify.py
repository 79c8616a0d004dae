"""`csea verify` against a file another tool rewrote: one stored v_max changed through pyarrow,
the file's metadata kept, is caught by re-simulation, naming the design and both values."""

import math

import pyarrow as pa
import pyarrow.parquet as pq

import csea

from _cli import cli, needs_cli

SPEC = """
name = "tampered"
[base]
horizon = 0.2
[axes]
m2 = { values = [0.005, 0.01, 0.02] }
km = { values = [1.0, 2.0] }
"""


def tamper(path, design, column):
    """Rewrites `path` with `column` of `design` nudged by one unit in its last place, the file's
    key-value metadata (its provenance) kept."""
    kept = {k: v for k, v in pq.read_metadata(path).metadata.items() if k != b"ARROW:schema"}
    table = pq.read_table(path)
    values = table.column(column).to_pylist()
    old = values[design]
    values[design] = math.nextafter(old, math.inf)
    i = table.schema.get_field_index(column)
    table = table.set_column(i, table.schema.field(i), pa.array(values, type=pa.float64()))
    pq.write_table(table.replace_schema_metadata(kept), path)
    return old, values[design]


@needs_cli
def test_a_changed_value_is_caught_naming_the_design_and_both_values(tmp_path):
    out = tmp_path / "tampered.parquet"
    csea.sweep(SPEC, out=out)
    assert csea.verify(out, resimulate="all")["ok"]
    old, new = tamper(out, 4, "v_max")
    assert csea.metadata(out)["csea.spec"] == SPEC, "pyarrow kept the provenance"
    report = csea.verify(out, resimulate="all")
    assert not report["ok"]
    assert report["files"][0]["differences"] == [
        {"design": 4, "column": "v_max", "stored": repr(new), "computed": repr(old)}
    ]
    done = cli("verify", out, "--resimulate", "all", check=False)
    assert done.returncode == 1, done.stderr
    assert f"design 4 v_max: stored {new!r}, computed {old!r}" in done.stdout
