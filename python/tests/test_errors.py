"""Errors in Python's terms: an existing output names `force=True` (and `resume=True`), never the
command line's flags, and the remedy works."""

import pytest

import csea

SPEC = """
name = "errors"
[base]
horizon = 0.2
[axes]
km = { values = [0.5, 2.0] }
"""


def test_an_existing_output_names_pythons_remedy(tmp_path):
    out = tmp_path / "errors.parquet"
    csea.sweep(SPEC, out=out)
    with pytest.raises(ValueError) as e:
        csea.sweep(SPEC, out=out)
    message = str(e.value)
    assert "exists; pass force=True to overwrite it" in message, message
    assert "resume=True" in message and "--force" not in message and "--resume" not in message
    assert csea.sweep(SPEC, out=out, force=True).height == 2
