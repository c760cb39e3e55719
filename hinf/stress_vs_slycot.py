#!/usr/bin/env python3
"""Extra stress run against slycot (not part of pytest): N random continuous plants,
n in {3, 6, 10, 15, 20, 30}, D11 != 0, D22 != 0, using the helpers of
tests/python/test_hinf_slycot.py.

    .venv/bin/python hinf/stress_vs_slycot.py 150 [HINFSYN_BIN]
"""
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "python"))
import test_hinf_slycot as T  # noqa: E402

if len(sys.argv) > 2:
    T.BIN = Path(sys.argv[2])
shapes = [
    (n, nw, nz, nu, ny)
    for n in (3, 6, 10, 15, 20, 30)
    for (nw, nz, nu, ny) in ((2, 2, 1, 1), (4, 3, 2, 2), (5, 5, 3, 2))
]
bad = []
worst = worstc = 0.0
cnt = 0
td = Path(tempfile.mkdtemp())
for seed in range(5000, 5000 + int(sys.argv[1] if len(sys.argv) > 1 else 150)):
    shape = shapes[seed % len(shapes)]
    n, nw, nz, nu, ny = shape
    A, B, C, D, dt = T.random_plant(seed, shape)
    try:
        res = T.run_ours(td, A, B, C, D, None, ny, nu)
    except AssertionError as e:
        bad.append((seed, shape, str(e)[:200]))
        continue
    g = T.slycot_gamma_opt(A, B, C, D, nu, ny, res["gamma_opt"], False, rtol=1e-6)
    rel = abs(g - res["gamma_opt"]) / g
    Acl, Bcl, Ccl, Dcl = T.closed_loop(A, B, C, D, res["controller"], ny, nu)
    gc, _ = T.ab13dd_norm(Acl, Bcl, Ccl, Dcl, False)
    relc = abs(gc - res["closed_loop_norm"]) / gc
    cnt += 1
    if rel > 1e-3 or relc > 1e-6 or gc < g * (1 - 1e-4):
        bad.append((seed, shape, rel, relc, res["gamma_opt"], g))
    worst = max(worst, rel)
    worstc = max(worstc, relc)
print(f"ok {cnt}, worst gamma_opt rel diff {worst:.2e}, worst closed-loop norm rel diff {worstc:.2e}")
for b in bad:
    print("BAD", b)
sys.exit(1 if bad else 0)
