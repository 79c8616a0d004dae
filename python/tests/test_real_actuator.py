"""A real actuator (docs/model.md, "A real actuator"): the driver's force limit, the CVT's
efficiency and the energy budget, checked against an implementation of the Euler scheme written
here from the model's text (no code of the engine): docs/model.md's reference values to their
printed digits, and random designs (both transmissions and contact rules, linear and knots
profiles, finite and infinite force limits, η from 0.7 to 1) through `csea stroke --json` and
through a sweep's parquet file, every output to 1e-9 relative (1e-12 absolute near 0).
"""

import json
import math
import random

import polars as pl
import pytest

from _cli import cli, needs_cli

OUTPUTS = [
    "v_max", "t_liftoff", "height", "peak_output_force", "peak_actuator_velocity", "v_liftoff",
    "height_liftoff", "x_liftoff", "apex_height", "motor_work", "joule_heat",
    "electrical_energy", "cvt_loss", "hard_stop_loss", "spring_energy_liftoff",
    "jump_efficiency", "energy_residual",
]


def gearing(knots, stroke, x_b):
    """(x_in, Gr) at output x_b of a ratio linear between `knots` at evenly spaced inputs."""
    if not knots:
        return x_b, 1.0
    h = stroke / (len(knots) - 1)
    seg, start, at = 0, 0.0, 0.0
    for j in range(len(knots) - 1):
        if x_b >= at:
            seg, start = j, at
        at += 0.5 * (knots[j] + knots[j + 1]) * h
    g = knots[seg]
    slope = (knots[seg] - knots[seg + 1]) / h
    d = x_b - start
    root = math.sqrt(g * g - 2 * slope * d)
    return seg * h + 2 * d / (g + root), root


def stroke(p):
    """One Euler stroke of the parameters `p` (the CLI's JSON names; a null force_limit is none)."""
    sea = p["transmission"] == "sea"
    if sea:
        knots = []
    elif p["profile"] == "linear":
        knots = [p["g0"], p["g0"] - p["r"] * p["stroke"]]
    else:
        knots = [p[f"gr_{j}"] for j in range(int(p["knots"]))]
    f_lim = math.inf if p.get("force_limit") is None else p["force_limit"]
    eta = 1.0 if sea else p["cvt_efficiency"]
    k, m2, M, km = p["spring_k"], p["m2"], p["body_mass"], p["km"]
    x_max, dt, g = p["stroke"], p["dt"], p["gravity"]

    def forces(x_u, v_u, x_b):
        x_in, gr = gearing(knots, x_max, x_b)
        f_in = k * (x_u - x_in)
        f_act = min(max(p["stall_force"] - km * v_u, -f_lim), f_lim)
        return x_in, f_in, eta * f_in / gr, f_act

    x_u = v_u = x_b = v_b = 0.0
    v_max = peak_f = peak_vu = 0.0
    work = joule = cvt = stop = 0.0
    n = round(p["horizon"] / dt)
    for i in range(n + 1):
        x_in, f_in, f_out, f_act = forces(x_u, v_u, x_b)
        off = p["contact"] == "unilateral" and x_b > 0 and f_out <= 0 and i < n
        if off or x_b >= x_max:
            spring = 0.5 * f_in * f_in / k
            kinetic = 0.5 * M * v_b * v_b
            electrical = work + joule if km > 0 else None
            stored = spring + 0.5 * m2 * v_u * v_u + m2 * g * x_u + kinetic + M * g * x_b
            return dict(
                status="lift_off", steps=i, v_max=v_max, t_liftoff=i * dt,
                height=v_max ** 2 / (2 * g), peak_output_force=peak_f,
                peak_actuator_velocity=peak_vu, v_liftoff=v_b, height_liftoff=v_b ** 2 / (2 * g),
                x_liftoff=x_b, apex_height=x_b + v_b ** 2 / (2 * g), motor_work=work,
                joule_heat=joule if km > 0 else None, electrical_energy=electrical,
                cvt_loss=None if sea else cvt, hard_stop_loss=stop, spring_energy_liftoff=spring,
                jump_efficiency=None if electrical is None else kinetic / electrical,
                energy_residual=work - stored - (0.0 if sea else cvt) - stop,
            )
        if i == n:
            return dict(status="no_lift_off", steps=n)
        a_u = (f_act - f_in - m2 * g) / m2
        a_b = f_out / M - g
        if x_b <= 0 and v_b <= 0 and a_b < 0:
            a_b, v_b = 0.0, 0.0
        peak_f = max(peak_f, f_out)
        x_u0 = x_u
        v_u += a_u * dt
        x_u += v_u * dt
        v_b += a_b * dt
        x_b += v_b * dt
        if x_u >= x_max:
            if v_u > 0:
                stop += 0.5 * m2 * v_u * v_u
            x_u, v_u = x_max, min(v_u, 0.0)
        x_b = max(x_b, 0.0)
        v_max, peak_vu = max(v_max, v_b), max(peak_vu, v_u)
        work += f_act * (x_u - x_u0)
        if km > 0:
            joule += f_act * f_act / km * dt
        x_in_after = forces(x_u, v_u, x_b)[0]
        cvt += (1 - eta) * f_in * (x_in_after - x_in)


def random_design(rng):
    """Assignments of one design with a real actuator (None-free; the CLI judges validity)."""
    p = {
        "m2": 10 ** rng.uniform(-3, -1),
        "km": 0.0 if rng.random() < 0.2 else rng.uniform(0, 5),
        "spring_k": rng.uniform(20, 100),
        "body_mass": rng.uniform(0.05, 0.3),
        "transmission": rng.choice(["cvt", "cvt", "sea"]),
        "contact": rng.choice(["unilateral", "bilateral"]),
        "horizon": 0.4,
    }
    if rng.random() < 0.5:
        p["force_limit"] = rng.uniform(0.3, 1.5) * 9.81
    if p["transmission"] == "cvt":
        p["cvt_efficiency"] = rng.uniform(0.7, 1.0)
        if rng.random() < 0.5:
            k = rng.randint(2, 8)
            p["profile"], p["knots"] = "knots", k
            for j in range(k):
                p[f"gr_{j}"] = rng.uniform(0.05, 4.0)
            return p
    p["g0"] = rng.uniform(1.2, 3.0)
    p["r"] = rng.uniform(-10, 0.99 * p["g0"] ** 2 / (2 * 0.2))
    return p


def agrees(got, ref, p):
    assert (got["status"], got["steps"]) == (ref["status"], ref["steps"]), p
    for key in OUTPUTS:
        want = ref.get(key)
        if want is None:
            assert got[key] is None, (key, p)
        else:
            assert got[key] == pytest.approx(want, rel=1e-9, abs=1e-12), (key, p)


def stroke_json(*sets):
    args = [a for s in sets for a in ("--set", s)]
    return json.loads(cli("stroke", *args, "--json").stdout)


@needs_cli
def test_the_reference_values_of_docs_model_md():
    r6 = lambda x: None if x is None else round(x, 6)
    rows = [  # sim, transmission, W, joule, electrical, cvt_loss, hard stop, spring, efficiency
        ("0", "cvt", 1.962, None, None, 0.0, 0.966855, 0.007585, None),
        ("0", "sea", 1.962, None, None, None, 0.977323, 0.000003, None),
        ("2", "cvt", 0.955153, 3.998494, 4.953647, 0.0, 0.008940, 0.006969, 0.146721),
        ("2", "sea", 0.861805, 2.693139, 3.554944, None, 0.027136, 0.000002, 0.176342),
    ]
    for km, t, w, joule, elec, cvt, stop, spring, eff in rows:
        got = stroke_json(f"km={km}", f"transmission={t}")
        assert ref_digits(got) == (w, joule, elec, cvt, stop, spring, eff), (km, t)
    got = stroke_json("km=2", "cvt_efficiency=0.9")
    assert (r6(got["v_liftoff"]), round(got["t_liftoff"], 4)) == (3.578729, 0.152)
    assert (r6(got["cvt_loss"]), r6(got["electrical_energy"])) == (0.093209, 5.353465)
    for t, v, e in [("cvt", 3.363412, 3.087787), ("sea", 3.516730, 2.474097)]:
        got = stroke_json("km=2", "force_limit=6", f"transmission={t}")
        assert (r6(got["v_liftoff"]), r6(got["electrical_energy"])) == (v, e), t


def ref_digits(got):
    keys = ["motor_work", "joule_heat", "electrical_energy", "cvt_loss", "hard_stop_loss",
            "spring_energy_liftoff", "jump_efficiency"]
    return tuple(None if got[k] is None else round(got[k], 6) for k in keys)


@needs_cli
def test_stroke_json_equals_an_independent_implementation():
    rng = random.Random(47)
    checked = limited = lossy = 0
    while checked < 60:
        p = random_design(rng)
        args = [a for k, v in p.items() for a in ("--set", f"{k}={v}")]
        run = cli("stroke", *args, "--json", check=False)
        if run.returncode == 2:  # a profile whose ratio reaches zero inside the stroke
            continue
        assert run.returncode == 0, run.stderr
        got = json.loads(run.stdout)
        agrees(got, stroke(got), p)
        checked += 1
        limited += "force_limit" in p
        lossy += p.get("cvt_efficiency", 1.0) < 1.0
    assert limited >= 15 and lossy >= 15


SPEC = """
name = "real_actuator"
[base]
horizon = 0.4
[axes]
transmission = { values = ["cvt", "sea"] }
force_limit = { values = [inf, 6.0] }
cvt_efficiency = { values = [1.0, 0.85] }
m2 = { spacing = "geometric", from = 0.005, to = 0.05, points = 3 }
km = { values = [0.0, 2.0] }
"""


@needs_cli
def test_a_sweeps_parquet_equals_an_independent_implementation(tmp_path):
    spec = tmp_path / "real.toml"
    spec.write_text(SPEC)
    out = tmp_path / "real.parquet"
    cli("sweep", spec, "--out", out, "--quiet")
    df = pl.read_parquet(out)
    assert df.height == 2 * 2 * 2 * 3 * 2
    for row in df.iter_rows(named=True):
        agrees(row, stroke(row), row)
