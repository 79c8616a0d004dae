"""The parts of a results file the page checksums do not cover: a bit flipped in a footer
statistic, a byte of the stored sweep file changed, a bit flipped in a page header, and a file cut
short are each refused by ``csea info``, ``verify``, ``fit`` and ``map`` (exit 2; ``verify``
reports the file not verified, exit 1) and by the package (:class:`csea.CorruptFileError`),
naming where; pyarrow, polars and DuckDB read the untouched file with working filters, and
DuckDB finds the units with one query (docs/formats.md)."""

import json
import struct
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

import csea

from _cli import cli, needs_cli

SPEC = """
name = "faults"
[base]
horizon = 0.2
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 12 }
km = { spacing = "linear", from = 0.0, to = 5.0, points = 10 }
"""


def footer_start(data):
    return len(data) - 8 - struct.unpack("<I", data[-8:-4])[0]


def column_chunk(path, name, group=0):
    rg = pq.read_metadata(path).row_group(group)
    return next(rg.column(i) for i in range(rg.num_columns) if rg.column(i).path_in_schema == name)


def statistic(data, path):
    """One bit of v_liftoff's maximum in the footer's statistics."""
    at = bytes(data).index(struct.pack("<d", column_chunk(path, "v_liftoff").statistics.max), footer_start(data))
    data[at + 6] ^= 0x01


def spec(data, path):
    """One digit of the stored sweep file (`0.2` becomes `0.7`)."""
    text = pq.read_metadata(path).metadata[b"csea.spec"]
    at = bytes(data).index(text, footer_start(data)) + text.index(b"0.2")
    data[at + 2] = ord("7")


def header(data, path):
    """One bit of the first data page header of v_max (a size field, outside the page's CRC)."""
    data[column_chunk(path, "v_max").data_page_offset + 2] ^= 0x04


def truncated(data, path):
    del data[-100:]


FAULTS = {
    "statistic": (statistic, "footer_sha256"),
    "spec": (spec, "csea.spec_sha256"),
    "header": (header, "column `v_max`"),
    "truncated": (truncated, "PAR1"),
}


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    out = tmp_path_factory.mktemp("faults") / "good.parquet"
    csea.sweep(SPEC, out=out)
    return out


def faulty(good, tmp_path, fault):
    data = bytearray(good.read_bytes())
    FAULTS[fault][0](data, good)
    out = tmp_path / f"{fault}.parquet"
    out.write_bytes(bytes(data))
    return out


@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_each_fault_is_refused_by_the_package_naming_where(good, tmp_path, fault):
    out = faulty(good, tmp_path, fault)
    where = FAULTS[fault][1]
    for read in (csea.read, csea.fit):
        with pytest.raises(csea.CorruptFileError, match="is corrupted") as e:
            read(out)
        assert where in str(e.value), str(e.value)
    report = csea.verify(out, resimulate=0)
    assert not report["ok"]
    damage = report["files"][0]["damaged"] or report["files"][0]["corrupt"]["fault"]
    assert damage, report


@needs_cli
@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_each_fault_is_refused_by_every_command_with_its_exit_code(good, tmp_path, fault):
    out = faulty(good, tmp_path, fault)
    where = FAULTS[fault][1]
    for args in (["info", out], ["fit", out], ["map", out, "--out", tmp_path / "maps"]):
        r = cli(*args, check=False)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert "is corrupted" in r.stderr and where in r.stderr, r.stderr
    r = cli("verify", out, check=False)
    assert r.returncode == 1 and "NOT verified" in r.stdout, r.stdout
    assert where in r.stdout, r.stdout


@needs_cli
def test_the_untouched_file_is_verified_footer_and_statistics_included(good):
    r = cli("verify", good)
    assert "footer       checked against its SHA-256" in r.stdout, r.stdout
    assert "statistics   " in r.stdout and "all equal" in r.stdout, r.stdout
    assert "sweep file   its stored text gives its csea.spec_sha256" in r.stdout, r.stdout
    info = cli("info", good).stdout
    assert "footer       checked against its SHA-256" in info, info
    assert "(the stored sweep file's: checked)" in info, info


def test_filters_on_a_float_and_a_text_column_work_in_pyarrow_polars_and_duckdb(good):
    pl = pytest.importorskip("polars")
    frame = csea.read(good)
    want = frame.filter(pl.col("v_liftoff") > 2.4).height
    assert 0 < want < frame.height
    assert pq.read_table(good, filters=[("v_liftoff", ">", 2.4)]).num_rows == want
    assert pq.read_table(good, filters=[("status", "=", "lift_off")]).num_rows == frame.filter(
        pl.col("status") == "lift_off"
    ).height
    assert pl.scan_parquet(good).filter(pl.col("v_liftoff") > 2.4).collect().height == want
    duckdb = duckdb_module()
    assert duckdb.sql(f"select count(*) from '{good}' where v_liftoff > 2.4").fetchall()[0][0] == want


def duckdb_module():
    try:
        import duckdb
    except ImportError:
        subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "duckdb"], check=True)
        import duckdb
    return duckdb


def test_duckdb_finds_the_units_with_one_query(good):
    duckdb = duckdb_module()
    # The query docs/formats.md shows.
    rows = duckdb.sql(
        f"select decode(value) from parquet_kv_metadata('{good}') where decode(key) = 'csea.units'"
    ).fetchall()
    units = json.loads(rows[0][0])
    assert units == csea.units(good)
    assert units["v_liftoff"] == "m/s" and units["km"] == "N·s/m" and units["m2"] == "kg"


@needs_cli
def test_a_polars_round_trip_drops_the_provenance_and_info_says_what_it_lacks(good, tmp_path):
    pl = pytest.importorskip("polars")
    again = tmp_path / "again.parquet"
    csea.read(good).write_parquet(again)
    assert pl.read_parquet(again).equals(csea.read(good))
    assert b"csea.spec" not in (pq.ParquetFile(again).metadata.metadata or {})
    r = cli("info", again, check=False)
    assert r.returncode == 2, r.stderr
    for lacks in ("csea.spec_sha256", "csea.units", "another tool"):
        assert lacks in r.stderr, r.stderr
