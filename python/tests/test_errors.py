"""Errors in Python's terms: an existing output names `force=True` (and `resume=True`), never the
command line's flags, and the remedy works."""

import pytest

import csea

from _cli import cli, needs_cli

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


@needs_cli
def test_both_edges_check_a_request_by_its_one_definition():
    """The package checks nothing itself: a bad request gets the message the command line prints
    for the same request: the same words, the package naming the request's field (``knots =
    9``), never a flag, where the command line names the flag typed (``--knots 9``)."""
    import re

    def as_flags(message):
        m = re.match(r"([a-z][a-z0-9_]*) = (.*)", message, re.S)
        return message if m is None else f"--{m.group(1).replace('_', '-')} {m.group(2)}"

    for kwargs, args in [
        ({"profile": "knots", "knots": 9}, ["--profile", "knots", "--knots", "9"]),
        ({"objective": "min-peak-force"}, ["--objective", "min-peak-force"]),
        ({"g0": 3.0}, ["--set", "g0=3"]),
    ]:
        with pytest.raises(ValueError) as e:
            csea.optimize(**kwargs)
        out = cli("optimize", *args, check=False)
        assert out.returncode == 2, out.stderr
        assert out.stderr.strip() == f"error: {as_flags(str(e.value))}", (kwargs, out.stderr, str(e.value))
        assert "--" not in str(e.value), str(e.value)


def test_reports_come_as_python_values():
    """Reports are dicts of Python numbers and lists, not JSON text to parse."""
    stroke = csea.stroke(km=2.0)
    assert isinstance(stroke, dict) and isinstance(stroke["v_liftoff"], float)
    best = csea.optimize(km=2.0)
    assert isinstance(best["euler_check"]["euler"], list)
