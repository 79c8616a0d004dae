"""Page checksums: every page of a file csea writes carries its CRC-32, which pyarrow checks
(``page_checksum_verification=True``); one flipped byte inside a data page is refused by pyarrow
and by the package (``csea.read``, ``csea.fit``: :class:`csea.CorruptFileError`, a
:class:`ValueError`, naming the row group, the column and the designs), and makes ``csea.verify``
report the file not ok. A file another tool wrote without checksums is read, and said unchecked."""

import pyarrow.parquet as pq
import pytest

import csea

from _cli import cli, needs_cli

SPEC = """
name = "checksums"
[base]
horizon = 0.2
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 12 }
km = { spacing = "linear", from = 0.0, to = 5.0, points = 10 }
"""


def inside_last_page(path, column):
    """A byte in the last page's data of `column`'s chunk (row group 0): 4 bytes before the chunk's
    end (its pages; the column metadata follows them)."""
    meta = pq.read_metadata(path).row_group(0)
    chunk = next(meta.column(i) for i in range(meta.num_columns) if meta.column(i).path_in_schema == column)
    start = chunk.dictionary_page_offset if chunk.has_dictionary_page else chunk.data_page_offset
    return start + chunk.total_compressed_size - 4


def flip(path, at):
    data = bytearray(path.read_bytes())
    data[at] ^= 0x01
    path.write_bytes(bytes(data))


def test_pyarrow_checks_every_page_of_what_csea_writes(tmp_path):
    out = tmp_path / "checksums.parquet"
    frame = csea.sweep(SPEC, out=out)
    table = pq.read_table(out, page_checksum_verification=True)
    assert table.num_rows == frame.height == 240
    report = csea.verify(out, resimulate=0)
    assert report["ok"] and report["files"][0]["pages_unchecked"] == 0
    assert report["files"][0]["pages_checked"] >= 38


@pytest.mark.parametrize("column", ["t_liftoff", "km", "status"])
def test_a_flipped_byte_in_a_data_page_is_refused_naming_the_column(tmp_path, column):
    out = tmp_path / "checksums.parquet"
    csea.sweep(SPEC, out=out)
    flip(out, inside_last_page(out, column))
    with pytest.raises(OSError, match="CRC checksum verification failed"):
        pq.read_table(out, page_checksum_verification=True)
    named = f"row group 0, column `{column}` (designs 0..=239)"
    with pytest.raises(csea.CorruptFileError, match=r"fails its CRC-32") as e:
        csea.read(out)
    assert isinstance(e.value, ValueError) and named in str(e.value)
    with pytest.raises(csea.CorruptFileError, match=named.replace("(", r"\(").replace(")", r"\)")):
        csea.fit(out)
    report = csea.verify(out)
    assert not report["ok"] and report["files"][0]["corrupt"]["column"] == column


@needs_cli
def test_a_file_without_checksums_is_read_and_said_unchecked(tmp_path):
    out = tmp_path / "checksums.parquet"
    csea.sweep(SPEC, out=out)
    # Rewritten by pyarrow without page checksums (its default), the provenance kept but not the
    # footer's digest, which is of the bytes csea wrote (docs/formats.md).
    dropped = (b"ARROW:schema", b"csea.footer_sha256")
    kept = {k: v for k, v in pq.read_metadata(out).metadata.items() if k not in dropped}
    table = pq.read_table(out)
    pq.write_table(table.replace_schema_metadata(kept), out, write_page_checksum=False)
    assert csea.read(out).height == 240
    info = cli("info", out)
    assert "unchecked: none of the" in info.stdout, info.stdout
    assert "footer       unchecked" in info.stdout, info.stdout
    report = csea.verify(out, resimulate="all")
    assert report["ok"] and report["files"][0]["pages_checked"] == 0, report
