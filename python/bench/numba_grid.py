"""csea against a parallel numba loop on the 300 × 300 × 2 grid (180,000 designs), issue #18.

numba: one design per `prange` iteration, docs/model.md's semi-implicit Euler step (dt = 1e-4 s,
horizon 0.2 s), compute alone (the JIT compile is done before timing, nothing is written).
csea: the whole `csea sweep` process (start-up, compute, the parquet file with its provenance),
and `csea.sweep` from Python (the frame in memory). Both on the same threads; best of --repeat.

    pip install numba ./python
    python python/bench/numba_grid.py [--threads 2] [--repeat 5] [--csea target/release/csea]

It checks that numba's v_max equals csea's (to 1e-9) before it prints any time.
"""

import argparse
import math
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SPEC = """name = "numba300"
description = "300 x 300 x 2 designs over the Fig. 5 ranges (issue #18's numba comparison)"
[base]
horizon = 0.2
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 300 }
km = { spacing = "geometric", from = 0.01, to = 5.0, points = 299, include_zero = true }
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--csea", default=str(ROOT / "target" / "release" / "csea"))
    args = ap.parse_args()
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    import numba
    from numba import njit, prange

    import csea

    @njit(cache=False, fastmath=False)
    def stroke(cvt, m2, km):
        M, g, x_max, k, F0, G0, R, dt = 0.1, 9.81, 0.2, 49.05, 9.81, 2.0, 9.9, 1e-4
        n_max = 2000  # round(0.2 / 1e-4)
        x_u = v_u = x_b = v_b = 0.0
        v_max = 0.0
        for n in range(1, n_max + 1):
            if cvt:
                x_in = 2.0 * x_b / (G0 + math.sqrt(G0 * G0 - 2.0 * R * x_b))
                gr = G0 - R * x_in
            else:
                x_in = x_b
                gr = 1.0
            f_in = k * (x_u - x_in)
            f_out = f_in / gr
            a_u = (F0 - km * v_u - f_in - m2 * g) / m2
            a_b = f_out / M - g
            if x_b <= 0.0 and v_b <= 0.0 and a_b < 0.0:
                a_b = 0.0
                v_b = 0.0
            v_u += a_u * dt
            x_u += v_u * dt
            v_b += a_b * dt
            x_b += v_b * dt
            if x_u >= x_max:
                x_u = x_max
                v_u = min(v_u, 0.0)
            x_b = max(x_b, 0.0)
            v_max = max(v_max, v_b)
            if x_b >= x_max:
                return v_max
        return math.nan

    @njit(parallel=True)
    def grid(cvt, m2, km, out):
        for i in prange(out.shape[0]):
            out[i] = stroke(cvt[i], m2[i], km[i])

    df = csea.sweep(SPEC, threads=args.threads)
    cvt = (df["transmission"] == "cvt").to_numpy()
    m2 = df["m2"].to_numpy()
    km = df["km"].to_numpy()
    out = np.empty(df.height)
    grid(cvt, m2, km, out)  # the JIT compile, not timed
    want = df["v_max"].fill_null(float("nan")).to_numpy()
    same = np.allclose(out, want, rtol=1e-9, atol=0.0, equal_nan=True)
    if not same:
        raise SystemExit("numba's v_max differs from csea's: the comparison would be meaningless")

    def best(f):
        times = []
        for _ in range(args.repeat):
            s = time.perf_counter()
            f()
            times.append(time.perf_counter() - s)
        return min(times)

    t_numba = best(lambda: grid(cvt, m2, km, out))
    with tempfile.TemporaryDirectory() as d:
        spec = Path(d) / "numba300.toml"
        spec.write_text(SPEC)
        res = Path(d) / "r.parquet"
        cmd = [args.csea, "sweep", str(spec), "--out", str(res), "--force", "--quiet",
               "--threads", str(args.threads)]
        t_cli = best(lambda: subprocess.run(cmd, check=True))
    t_py = best(lambda: csea.sweep(SPEC, threads=args.threads))
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"{df.height} designs on {args.threads} threads, {cpu}; numba {numba.__version__}; "
          f"best of {args.repeat}; v_max equal to 1e-9")
    print(f"  numba prange loop, compute only   {t_numba:8.3f} s")
    print(f"  csea sweep, whole process         {t_cli:8.3f} s   {t_numba / t_cli:5.1f}x numba")
    print(f"  csea.sweep from Python (frame)    {t_py:8.3f} s   {t_numba / t_py:5.1f}x numba")


if __name__ == "__main__":
    main()
