"""The package does what the CLI does: each function's answer equals the CLI's for the same
request (sensitivity, map, the Pareto front, the optimiser's map, a shipped sweep by name from any
directory, many strokes at once), ``dir(csea)`` is the API, and the ``.pyi`` stub declares every
function with the package's own parameters and defaults."""

import ast
import inspect
import json
import os
from pathlib import Path

import numpy as np
import pytest

import csea

from _cli import ROOT, cli, needs_cli

SAMPLED = """
name = "parity_sample"
[base]
horizon = 1.0
[axes]
transmission = { values = ["cvt", "sea"] }
[sample]
method = "saltelli"
points = 16
second_order = false
m2 = { from = 0.005, to = 0.02 }
km = { from = 0.5, to = 3.0 }
"""

GRID = """
name = "parity_grid"
[base]
horizon = 0.3
[axes]
m2 = { values = [0.005, 0.01, 0.02] }
km = { values = [1.0, 2.0, 3.0] }
stroke = { values = [0.15, 0.2] }
"""


def test_dir_is_the_api():
    public = {n for n in dir(csea) if not n.startswith("_")}
    assert public == set(csea.__all__) | {"CHUNK_DESIGNS", "GR_BOX"}, public


def test_the_stub_declares_every_function_with_the_packages_parameters():
    stub = ast.parse((ROOT / "python" / "csea" / "__init__.pyi").read_text())
    declared = {f.name: f for f in stub.body if isinstance(f, ast.FunctionDef)}
    for name in csea.__all__:
        obj = getattr(csea, name)
        if not inspect.isfunction(obj):
            continue
        assert name in declared, f"the .pyi lacks {name}"
        f = declared[name]
        params = [a.arg for a in f.args.posonlyargs + f.args.args + f.args.kwonlyargs]
        if f.args.kwarg:
            params.append(f.args.kwarg.arg)
        sig = inspect.signature(obj)
        assert params == list(sig.parameters), (name, params, list(sig.parameters))
        stub_defaults = [ast.literal_eval(d) for d in f.args.defaults] + [
            ast.literal_eval(d) for d in f.args.kw_defaults if d is not None
        ]
        defaults = [p.default for p in sig.parameters.values() if p.default is not inspect.Parameter.empty]
        assert stub_defaults == defaults, (name, stub_defaults, defaults)


def test_many_strokes_at_once_are_each_the_scalar_stroke():
    m2 = np.array([0.005, 0.01, 0.02])
    frame = csea.stroke(m2=m2, km=2.0, transmission="sea")
    assert frame.height == 3 and frame["m2"].to_list() == m2.tolist()
    for row, x in zip(frame.iter_rows(named=True), m2):
        one = csea.stroke(m2=float(x), km=2.0, transmission="sea")
        for c in ("v_max", "apex_height", "v_liftoff", "steps", "status"):
            assert row[c] == one[c], (c, row[c], one[c])
    with pytest.raises(ValueError, match="one length"):
        csea.stroke(m2=[0.01, 0.02], km=[1.0, 2.0, 3.0])


@needs_cli
def test_a_shipped_sweep_by_name_from_any_directory_is_the_clis(tmp_path, monkeypatch):
    out = tmp_path / "cli.parquet"
    cli("sweep", ROOT / "sweeps" / "table1.toml", "--out", out, "--quiet")
    monkeypatch.chdir(tmp_path)
    for name in ("table1", "sweeps/table1.toml"):
        assert csea.sweep(name).equals(csea.read(out)), name


@needs_cli
def test_fit_has_a_verdict_key_for_any_frame(tmp_path):
    frame = csea.sweep(GRID.replace("[axes]", "[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }"))
    assert csea.fit(frame, compare="transmission=cvt,sea", model="poly11")["verdict"] is None


@needs_cli
def test_sensitivity_is_the_clis(tmp_path):
    out = tmp_path / "s.parquet"
    csea.sweep(SAMPLED, out=out)
    mine = csea.sensitivity(out, z="v_liftoff", bootstrap=20, seed=3)
    theirs = json.loads(cli("sensitivity", out, "--z", "v_liftoff", "--bootstrap", 20, "--seed", 3, "--json").stdout)
    assert mine == theirs
    csea.sensitivity(out, z="v_liftoff", bootstrap=20, out=tmp_path / "chart")
    assert (tmp_path / "chart" / "sensitivity.png").exists()
    with pytest.raises(ValueError, match="v_lifoff"):
        csea.sensitivity(out, z="v_lifoff")


@needs_cli
def test_map_writes_the_clis_figures(tmp_path):
    out = tmp_path / "g.parquet"
    csea.sweep(GRID, out=out)
    mine = csea.map(out, tmp_path / "py", at={"stroke": 0.15})
    cli("map", out, "--at", "stroke=0.15", "--out", tmp_path / "cli")
    assert sorted(Path(p).name for p in mine) == ["map.png", "map.svg"]
    for p in mine:
        assert Path(p).read_bytes() == (tmp_path / "cli" / Path(p).name).read_bytes(), p
    with pytest.raises(ValueError, match="exists"):
        csea.map(out, tmp_path / "py", at=["stroke=0.15"])


@needs_cli
def test_the_pareto_front_is_the_clis(tmp_path):
    mine = csea.optimize(pareto=5, km=2.0, out=tmp_path / "py" / "front")
    theirs = json.loads(cli("optimize", "--pareto", 5, "--km", 2, "--json", "--out", tmp_path / "front").stdout)
    assert mine == theirs
    assert (tmp_path / "py" / "front.csv").read_bytes() == (tmp_path / "front.csv").read_bytes()


@needs_cli
def test_the_codesign_map_is_the_clis(tmp_path):
    spec = tmp_path / "motors.toml"
    spec.write_text('name = "motors"\n[axes]\ntransmission = { values = ["cvt", "sea"] }\nkm = { values = [2.0] }\n')
    mine = csea.codesign({"spring_k": (10.0, 200.0)}, sweep=spec, out=tmp_path / "py.parquet")
    cli("optimize", "--vary", "spring_k=10:200", "--sweep", spec, "--out", tmp_path / "cli.parquet", "--quiet")
    assert mine.equals(csea.read(tmp_path / "cli.parquet"))
    # The SEA's best spring, as the one-design co-design gives it.
    alone = csea.codesign({"spring_k": (10.0, 200.0)}, transmission="sea", km=2.0)
    sea = mine.filter(mine["transmission"] == "sea")
    assert sea["spring_k"].to_list() == [alone["vary"][0]["value"]]
    with pytest.raises(ValueError, match="sweep file"):
        csea.codesign({"spring_k": None}, sweep=spec, out=tmp_path / "x.parquet", stroke=0.15)


@needs_cli
def test_the_optimisers_map_is_the_clis(tmp_path):
    spec = tmp_path / "motors.toml"
    spec.write_text('name = "motors"\n[axes]\nkm = { values = [0.5, 2.0] }\n')
    mine = csea.optimize(sweep=spec, out=tmp_path / "py.parquet")
    cli("optimize", "--sweep", spec, "--out", tmp_path / "cli.parquet", "--quiet")
    assert mine.equals(csea.read(tmp_path / "cli.parquet"))
    # The same provenance but for the commit each was built from (one in CI; the footer's digest
    # covers nothing else that differs).
    skip = ("csea.git_commit", "csea.footer_sha256")
    py, theirs = (csea.metadata(tmp_path / f) for f in ("py.parquet", "cli.parquet"))
    assert {k: v for k, v in py.items() if k not in skip} == {k: v for k, v in theirs.items() if k not in skip}
