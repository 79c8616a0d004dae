"""Sampled sweeps against the field's own tools: a `[sample] method = "sobol"` sweep's points are
scipy's unscrambled Sobol' points (``scipy.stats.qmc.Sobol(d, scramble=False)``), a
``method = "saltelli"`` sweep's rows are SALib's (``SALib.sample.sobol.sample`` with
``scramble=False``), and ``csea sensitivity``'s S1, ST and S2 of its outputs equal
``SALib.analyze.sobol.analyze`` on the same outputs to 1e-9."""

import json
import math

import numpy as np
import polars as pl
import pytest

from _cli import cli, needs_cli

qmc = pytest.importorskip("scipy.stats.qmc")
SALib_sample = pytest.importorskip("SALib.sample.sobol")
SALib_analyze = pytest.importorskip("SALib.analyze.sobol")

# Ranges around the paper's design (docs/model.md) where every stroke lifts off within 1 s.
RANGES = {
    "m2": (0.005, 0.05, "geometric"),
    "km": (0.0, 0.5, "linear"),
    "body_mass": (0.08, 0.15, "linear"),
    "stall_force": (8.0, 12.0, "linear"),
}


def spec(method, points, extra=""):
    lines = [f'name = "{method}"', "[base]", "horizon = 1.0", "[sample]", f'method = "{method}"', f"points = {points}", extra]
    for name, (lo, hi, spacing) in RANGES.items():
        lines.append(f'{name} = {{ from = {lo}, to = {hi}, spacing = "{spacing}" }}')
    lines += ["[axes]", 'transmission = { values = ["cvt", "sea"] }']
    return "\n".join(lines) + "\n"


def unit(df):
    """The sampled columns mapped back to [0, 1)."""
    cols = []
    for name, (lo, hi, spacing) in RANGES.items():
        x = df[name].to_numpy()
        if spacing == "geometric":
            cols.append((np.log(x) - math.log(lo)) / (math.log(hi) - math.log(lo)))
        else:
            cols.append((x - lo) / (hi - lo))
    return np.column_stack(cols)


def sweep(tmp_path, text):
    path = tmp_path / "sample.toml"
    path.write_text(text)
    out = tmp_path / "sample.parquet"
    cli("sweep", path, "--out", out)
    return out


@needs_cli
def test_unscrambled_sobol_points_are_scipys(tmp_path):
    out = sweep(tmp_path, spec("sobol", 256))
    df = pl.read_parquet(out)
    assert df.height == 512
    for t in ["cvt", "sea"]:
        got = unit(df.filter(pl.col("transmission") == t))
        want = qmc.Sobol(d=4, scramble=False).random(256)
        assert np.abs(got - want).max() < 1e-12


@needs_cli
@pytest.mark.parametrize("second_order", [True, False])
def test_saltelli_sample_and_indices_equal_salibs(tmp_path, second_order):
    n = 128
    extra = f"second_order = {'true' if second_order else 'false'}"
    out = sweep(tmp_path, spec("saltelli", n, extra))
    df = pl.read_parquet(out)
    problem = {"num_vars": 4, "names": list(RANGES), "bounds": [[0, 1]] * 4}
    X = SALib_sample.sample(problem, n, calc_second_order=second_order, scramble=False)
    charts = tmp_path / "charts"
    report = json.loads(cli("sensitivity", out, "--z", "v_liftoff", "--compare", "transmission=cvt,sea", "--json", "--out", charts).stdout)
    assert (charts / "sensitivity.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "transmission = cvt" in (charts / "sensitivity.svg").read_text()
    assert report["params"] == list(RANGES)
    series = {a["series"]: a["indices"] for a in report["analyses"]}
    ys = {}
    for t in ["cvt", "sea"]:
        rows = df.filter(pl.col("transmission") == t)
        assert np.abs(unit(rows) - X).max() < 1e-12
        ys[t] = rows["v_liftoff"].to_numpy()
        assert not np.isnan(ys[t]).any()
    ys["Δ cvt − sea"] = ys["cvt"] - ys["sea"]
    for label, y in [("transmission = cvt", ys["cvt"]), ("transmission = sea", ys["sea"]), ("Δ cvt − sea", ys["Δ cvt − sea"])]:
        want = SALib_analyze.analyze(problem, y, calc_second_order=second_order, seed=1)
        got = series[label]
        np.testing.assert_allclose(got["s1"], want["S1"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(got["st"], want["ST"], rtol=0, atol=1e-9)
        if second_order:
            s2 = np.array([[np.nan if v is None else v for v in row] for row in got["s2"]])
            mask = ~np.isnan(want["S2"])
            np.testing.assert_allclose(s2[mask], want["S2"][mask], rtol=0, atol=1e-9)
            # Bootstrap intervals are drawn by another generator: the same size, not the same digits.
            assert np.allclose(got["s1_conf"], want["S1_conf"], rtol=0.5)
        else:
            assert got["s2"] is None


@needs_cli
def test_designs_that_did_not_lift_off_are_refused_unless_chosen(tmp_path):
    text = spec("saltelli", 16, "second_order = false").replace("horizon = 1.0", "horizon = 0.01")
    out = sweep(tmp_path, text)
    r = cli("sensitivity", out, "--z", "v_liftoff", check=False)
    assert r.returncode == 2
    assert "did not lift off" in r.stderr and "no_lift_off" in r.stderr
    fit = cli("fit", out, check=False)
    assert fit.returncode == 2 and "sensitivity" in fit.stderr


@needs_cli
def test_a_salib_sample_through_a_designs_file_gives_salibs_indices(tmp_path):
    """SALib's own Saltelli sample (scrambled, four parameters, second order) as a designs table,
    crossed with both transmissions by a sweep file's [axes]; the layout stated on the command
    line."""
    n = 64
    names = list(RANGES)
    problem = {"num_vars": 4, "names": names, "bounds": [[lo, hi] for lo, hi, _ in RANGES.values()]}
    problem["bounds"][0] = [0.005, 0.05]
    X = SALib_sample.sample(problem, n, calc_second_order=True, seed=7)
    designs = tmp_path / "salib.csv"
    pl.DataFrame({name: X[:, j] for j, name in enumerate(names)}).write_csv(designs)
    spec = tmp_path / "base.toml"
    spec.write_text('name = "salib"\n[base]\nhorizon = 1.0\n[axes]\ntransmission = { values = ["cvt", "sea"] }\n')
    out = tmp_path / "salib.parquet"
    cli("sweep", spec, "--designs", designs, "--out", out)
    df = pl.read_parquet(out)
    assert df.height == 2 * len(X)
    args = ["--saltelli", n, "--second-order", "--params", ",".join(names), "--z", "v_liftoff", "--json"]
    report = json.loads(cli("sensitivity", out, *args).stdout)
    for t in ["cvt", "sea"]:
        rows = df.filter(pl.col("transmission") == t)
        np.testing.assert_array_equal(rows.select(names).to_numpy(), X)
        want = SALib_analyze.analyze(problem, rows["v_liftoff"].to_numpy(), calc_second_order=True)
        got = next(a["indices"] for a in report["analyses"] if a["series"] == f"transmission = {t}")
        np.testing.assert_allclose(got["s1"], want["S1"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(got["st"], want["ST"], rtol=0, atol=1e-9)
        s2 = np.array([[np.nan if v is None else v for v in row] for row in got["s2"]])
        mask = ~np.isnan(want["S2"])
        np.testing.assert_allclose(s2[mask], want["S2"][mask], rtol=0, atol=1e-9)


@needs_cli
def test_a_bad_designs_file_is_refused_naming_its_row_and_column(tmp_path):
    designs = tmp_path / "bad.csv"
    designs.write_text("m2,km\n0.01,0.5\n0.02,-1.0\n")
    r = cli("sweep", "--designs", designs, "--out", tmp_path / "bad.parquet", check=False)
    assert r.returncode == 2
    assert "row 1 (line 3)" in r.stderr and "km" in r.stderr and "-1" in r.stderr
    assert not (tmp_path / "bad.parquet").exists()
    designs.write_text("m2,k_m\n0.01,0.5\n")
    r = cli("sweep", "--designs", designs, "--out", tmp_path / "bad.parquet", check=False)
    assert r.returncode == 2 and "column `k_m` is not a parameter" in r.stderr


@needs_cli
def test_csea_sweep_takes_a_designs_frame_as_the_cli_takes_its_file(tmp_path):
    import csea

    frame = pl.DataFrame({"m2": [0.01, 0.02, 0.005], "km": [0.5, 1.0, 0.0], "transmission": ["cvt", "sea", "cvt"]})
    base = 'name = "frame"\n[base]\nhorizon = 1.0\n'
    got = csea.sweep(base, designs=frame)
    csv = tmp_path / "frame.csv"
    frame.write_csv(csv)
    spec = tmp_path / "base.toml"
    spec.write_text(base)
    out = tmp_path / "frame.parquet"
    cli("sweep", spec, "--designs", csv, "--out", out)
    want = pl.read_parquet(out)
    assert got.columns == want.columns
    assert got["design"].to_list() == [0, 1, 2]
    assert got.select("m2", "km", "transmission", "v_liftoff", "v_max").equals(want.select("m2", "km", "transmission", "v_liftoff", "v_max"))
    with pytest.raises(ValueError, match="row 1, column `km`"):
        csea.sweep(designs=pl.DataFrame({"m2": [0.01, 0.02], "km": [0.5, -1.0]}))
    pandas = pytest.importorskip("pandas")
    again = csea.sweep(base, designs=frame.to_pandas())
    assert again["v_liftoff"].to_list() == got["v_liftoff"].to_list()
