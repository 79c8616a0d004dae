"""`csea verify` against a file another tool rewrote (pyarrow, the file's metadata kept): one
stored v_max changed is caught by re-simulation, naming the design and both values; a design id
out of place and a missing row are caught by the file's own checks."""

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


def rewrite(path, table):
    """Writes `table` over `path` with valid page checksums, the file's key-value metadata (its
    provenance) kept but for the footer's digest, which is of the bytes csea wrote."""
    dropped = (b"ARROW:schema", b"csea.footer_sha256")
    kept = {k: v for k, v in pq.read_metadata(path).metadata.items() if k not in dropped}
    pq.write_table(table.replace_schema_metadata(kept), path, write_page_checksum=True)


def tamper(path, design, column):
    """Rewrites `path` with `column` of `design` nudged by one unit in its last place, the file's
    key-value metadata (its provenance) kept."""
    table = pq.read_table(path)
    values = table.column(column).to_pylist()
    old = values[design]
    values[design] = math.nextafter(old, math.inf)
    i = table.schema.get_field_index(column)
    table = table.set_column(i, table.schema.field(i), pa.array(values, type=pa.float64()))
    rewrite(path, table)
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
    # Every page passes its CRC-32 (pyarrow wrote valid ones): only re-simulation catches it.
    assert report["files"][0]["corrupt"] is None and report["files"][0]["pages_unchecked"] == 0
    assert report["files"][0]["pages_checked"] > 0
    assert report["files"][0]["differences"] == [
        {"design": 4, "column": "v_max", "stored": repr(new), "computed": repr(old)}
    ]
    done = cli("verify", out, "--resimulate", "all", check=False)
    assert done.returncode == 1, done.stderr
    assert f"design 4 v_max: stored {new!r}, computed {old!r}" in done.stdout


def test_a_row_out_of_place_or_missing_is_caught(tmp_path):
    out = tmp_path / "tampered.parquet"
    csea.sweep(SPEC, out=out)
    table = pq.read_table(out)
    ids = table.column("design").to_pylist()
    ids[2], ids[3] = ids[3], ids[2]
    i = table.schema.get_field_index("design")
    rewrite(out, table.set_column(i, table.schema.field(i), pa.array(ids, type=pa.uint64())))
    f = csea.verify(out)["files"][0]
    assert tuple(f["id_out_of_place"]) == (2, 3) and f["rows"] == f["expected_rows"] == 6
    rewrite(out, pq.read_table(out).slice(0, 5))
    report = csea.verify(out)
    assert not report["ok"] and report["files"][0]["rows"] == 5
