#!/usr/bin/env python3
"""Time our `hinfsyn` binary against python-control's hinfsyn (SLICOT SB10AD via slycot)
on the benchmark plants (10, 25, 50, 100 states) written by examples/random_plants.rs.

Usage (from the repository root):
    CARGO_TARGET_DIR=/work/target-hinf cargo build -p hinf --release --bin hinfsyn --example random_plants
    /work/target-hinf/release/examples/random_plants /tmp/hinf-bench
    .venv-hinf/bin/python hinf/bench_vs_slycot.py /tmp/hinf-bench [HINFSYN_BIN] [TIMEOUT_S]

Columns:
  ours [s]       in-process synthesis time reported by the binary (elapsed_s: gamma
                 bisection to 1e-4 + controller + closed-loop H-inf verification)
  hinfsyn [s]    python-control control.hinfsyn (SB10AD's own gamma iteration), run in a
                 subprocess with a timeout (default 120 s)
  ratio          ours / hinfsyn
  ours/gamma     our time per gamma test (elapsed_s / number of gamma tests)
  sb10fd [s]     one slycot.sb10fd call at gamma = 1.01 gamma_opt (D22 zeroed): the cost of
                 one SLICOT feasibility test + controller, to compare kernels
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

# single-threaded BLAS for a fair comparison with our single-threaded code (and because
# multi-threaded OpenBLAS thrashes on the shared 2-core machine)
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402
import slycot  # noqa: E402

d = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/hinf-bench")
binary = sys.argv[2] if len(sys.argv) > 2 else "/work/target-hinf/release/hinfsyn"
timeout = float(sys.argv[3]) if len(sys.argv) > 3 else 120.0

CHILD = r"""
import json, sys, time
import numpy as np
import control
p = json.load(open(sys.argv[1]))
A, B, C, D = (np.array(p[k], dtype=float) for k in "ABCD")
P = control.ss(A, B, C, D)
t0 = time.perf_counter()
K, CL, gam, rcond = control.hinfsyn(P, p["nmeas"], p["ncon"])
print(json.dumps({"t": time.perf_counter() - t0, "gamma": float(gam)}))
"""

print(
    f"{'n':>4} {'gamma ours':>11} {'gamma hinfsyn':>13} {'ours [s]':>9} {'hinfsyn [s]':>11} "
    f"{'ratio':>7} {'ours/gamma':>10} {'sb10fd [s]':>10}"
)
for n in [10, 25, 50, 100]:
    f = d / f"plant_{n}.json"
    p = json.loads(f.read_text())
    A, B, C, D = (np.array(p[k], dtype=float) for k in "ABCD")
    ny, nu = p["nmeas"], p["ncon"]
    r = subprocess.run(
        [binary, str(f), "--nmeas", str(ny), "--ncon", str(nu), "-o", str(d / f"out_{n}.json")],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        print(n, "ours failed:", r.stderr.strip())
        continue
    res = json.loads((d / f"out_{n}.json").read_text())
    ours = res["elapsed_s"]
    per_gamma = ours / len(res["iterations"])
    # one sb10fd call at 1.01 gamma_opt
    m, pp = B.shape[1], C.shape[0]
    D0 = D.copy()
    D0[pp - ny :, m - nu :] = 0.0
    t0 = time.perf_counter()
    try:
        slycot.sb10fd(n, m, pp, nu, ny, 1.01 * res["gamma_opt"], A, B, C, D0)
        t_fd = time.perf_counter() - t0
    except Exception:  # noqa: BLE001
        t_fd = float("nan")
    try:
        c = subprocess.run(
            [sys.executable, "-c", CHILD, str(f)], capture_output=True, text=True, timeout=timeout
        )
        out = json.loads(c.stdout.strip().splitlines()[-1])
        t_ctl, g_ctl = out["t"], out["gamma"]
        ratio = f"{ours / t_ctl:7.3f}"
        t_s = f"{t_ctl:11.3f}"
    except subprocess.TimeoutExpired:
        g_ctl, ratio, t_s = float("nan"), "   n/a", f">{timeout:.0f} (killed)"
    print(
        f"{n:>4} {res['gamma_opt']:>11.6g} {g_ctl:>13.6g} {ours:>9.4f} {t_s:>11} {ratio} "
        f"{per_gamma:>10.4f} {t_fd:>10.4f}"
    )
