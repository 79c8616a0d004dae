"""Take-off as docs/model.md states it, checked against an independent implementation written here
from the model's text: random designs (linear and knots profiles, both transmissions, both contact
rules, wide m2, km, spring, body mass, G0, R) through `csea stroke --json` and through a sweep's
parquet file.
"""

import json
import math
import random

import polars as pl
import pytest

from _cli import cli, needs_cli


def gearing(knots, stroke, x_b):
    """(x_in, Gr) at output x_b of a ratio linear between `knots` at evenly spaced inputs."""
    if not knots:
        return x_b, 1.0
    h = stroke / (len(knots) - 1)
    starts = [0.0]
    for j in range(len(knots) - 1):
        starts.append(starts[-1] + 0.5 * (knots[j] + knots[j + 1]) * h)
    seg = max(j for j in range(len(knots) - 1) if x_b >= starts[j])
    g = knots[seg]
    slope = -(knots[seg + 1] - knots[seg]) / h
    d = x_b - starts[seg]
    root = math.sqrt(g * g - 2 * slope * d)
    return seg * h + 2 * d / (g + root), root


def stroke(p):
    """One Euler stroke of the parameters `p` (a dict of the CLI's JSON names)."""
    if p["transmission"] == "sea":
        knots = []
    elif p["profile"] == "linear":
        knots = [p["g0"], p["g0"] - p["r"] * p["stroke"]]
    else:
        knots = [p[f"gr_{j}"] for j in range(int(p["knots"]))]
    x_max, dt, g = p["stroke"], p["dt"], p["gravity"]
    x_u = v_u = x_b = v_b = 0.0
    v_max = peak_f = 0.0
    unilateral = p["contact"] == "unilateral"
    n = round(p["horizon"] / dt)
    for i in range(n):
        x_in, gr = gearing(knots, x_max, x_b)
        f_in = p["spring_k"] * (x_u - x_in)
        f_out = f_in / gr
        if unilateral and x_b > 0 and f_out <= 0:
            return dict(status="lift_off", steps=i, v_liftoff=v_b, x_liftoff=x_b, v_max=v_max,
                        peak_output_force=peak_f)
        a_u = (p["stall_force"] - p["km"] * v_u - f_in - p["m2"] * g) / p["m2"]
        a_b = f_out / p["body_mass"] - g
        if x_b <= 0 and v_b <= 0 and a_b < 0:
            a_b, v_b = 0.0, 0.0
        peak_f = max(peak_f, f_out)
        v_u += a_u * dt
        x_u += v_u * dt
        v_b += a_b * dt
        x_b += v_b * dt
        if x_u >= x_max:
            x_u, v_u = x_max, min(v_u, 0.0)
        x_b = max(x_b, 0.0)
        v_max = max(v_max, v_b)
        if x_b >= x_max:
            return dict(status="lift_off", steps=i + 1, v_liftoff=v_b, x_liftoff=x_b, v_max=v_max,
                        peak_output_force=peak_f)
    return dict(status="no_lift_off", steps=n)


def random_design(rng):
    """Assignments of one design beyond the paper's, or None where it is not a valid CVT."""
    p = {
        "m2": rng.uniform(1e-3, 0.1),
        "km": rng.uniform(0, 5),
        "spring_k": rng.uniform(20, 100),
        "body_mass": rng.uniform(0.05, 0.3),
        "transmission": rng.choice(["cvt", "cvt", "sea"]),
        "contact": rng.choice(["unilateral", "bilateral"]),
        "horizon": 0.4,
    }
    if p["transmission"] == "cvt" and rng.random() < 0.5:
        k = rng.randint(2, 8)
        p["profile"] = "knots"
        p["knots"] = k
        for j in range(k):
            p[f"gr_{j}"] = rng.uniform(0.05, 4.0)
    else:
        p["g0"] = rng.uniform(1.2, 3.0)
        p["r"] = rng.uniform(-10, 0.99 * p["g0"] ** 2 / (2 * 0.2))
    return p


def agrees(got, ref, p):
    assert got["status"] == ref["status"], p
    assert got["steps"] == ref["steps"], p
    if ref["status"] != "lift_off":
        assert got["v_liftoff"] is None and got["x_liftoff"] is None
        return
    for key in ("v_liftoff", "x_liftoff", "v_max", "peak_output_force"):
        assert got[key] == pytest.approx(ref[key], rel=1e-9, abs=1e-12), (key, p)
    assert got["height_liftoff"] == pytest.approx(ref["v_liftoff"] ** 2 / (2 * 9.81), rel=1e-12)


@needs_cli
def test_stroke_json_equals_an_independent_implementation():
    rng = random.Random(5)
    early = 0
    checked = 0
    while checked < 60:
        p = random_design(rng)
        args = [a for k, v in p.items() for a in ("--set", f"{k}={v}")]
        run = cli("stroke", *args, "--json", check=False)
        if run.returncode == 2:  # a profile whose ratio reaches zero inside the stroke
            continue
        assert run.returncode == 0, run.stderr
        got = json.loads(run.stdout)
        ref = stroke(got)
        agrees(got, ref, p)
        checked += 1
        early += ref["status"] == "lift_off" and ref["x_liftoff"] < got["stroke"]
    assert early >= 1, "no stroke took off by ground force"


# A shape that empties its spring early (docs/model.md) on a few motors and bodies, both rules.
SPEC = """
name = "liftoff"
[base]
horizon = 0.4
profile = "knots"
knots = 5
gr_0 = 2.976
gr_1 = 0.05
gr_2 = 0.05
gr_3 = 0.05
gr_4 = 0.261
[axes]
contact = { values = ["unilateral", "bilateral"] }
m2 = { spacing = "geometric", from = 0.005, to = 0.05, points = 4 }
km = { spacing = "linear", from = 1.0, to = 3.0, points = 3 }
body_mass = { values = [0.1, 0.2] }
"""


@needs_cli
def test_a_sweeps_parquet_equals_an_independent_implementation(tmp_path):
    spec = tmp_path / "liftoff.toml"
    spec.write_text(SPEC)
    out = tmp_path / "liftoff.parquet"
    cli("sweep", spec, "--out", out, "--quiet")
    df = pl.read_parquet(out)
    assert df.height == 2 * 4 * 3 * 2
    early = 0
    for row in df.iter_rows(named=True):
        ref = stroke(row)
        agrees(row, ref, row)
        early += ref["status"] == "lift_off" and ref["x_liftoff"] < row["stroke"]
    assert early >= 1
