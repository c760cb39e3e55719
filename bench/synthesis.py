#!/usr/bin/env python3
"""H∞ synthesis benchmark: our `hinfsyn` against SLICOT (python-control /
slycot) on the paper's six generalized plants and on random plants, in one run.

usage (repository root, after scripts/build.sh):
    .venv/bin/python bench/synthesis.py [--target DIR] [--sizes 10,25,50,100,200] [--timeout S]

For every plant:
  ours        `DIR/release/hinfsyn PLANT.json --nmeas --ncon -o OUT.json` (γ search to 1e-4
              relative + central controller at 1.01 γ_opt + closed-loop verification); wall
              time of the process and the in-process `elapsed_s`
  hinfsyn     `control.hinfsyn` (SLICOT SB10AD: its own γ iteration, continuous only), in a
              subprocess with a timeout
  sb10 bisect bisection of γ with slycot.sb10fd (continuous) / sb10dd (discrete) to 1e-4
              relative on the plant with D22 = 0 (loop shifting: same closed loops, same γ_opt)
Every γ is checked by recomputing ‖F_l(P, K)‖∞ of the returned controller with slycot.ab13dd
(and the closed loop's stability). Then the design pipeline
(`DIR/release/suspension-designs --resources /tmp/x --designs /tmp/y`, its own printed time, on
all cores and with `--threads 1`, `--pipeline-reps` times interleaved, optionally against an older
build given by `--pipeline-baseline EXE`) with its tuning syntheses and γ tests counted from its
output, and a fit t ∝ n^k over the random plants. `--pipeline-only` reruns just the pipeline.

Writes bench/synthesis.json and bench/SYNTHESIS.md, then re-renders bench/RESULTS.md (which
includes SYNTHESIS.md as its section "Synthesis").
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402
import slycot  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "bench"

CHILD = r"""
import json, sys, time
import numpy as np
import control
p = json.load(open(sys.argv[1]))
A, B, C, D = (np.array(p[k], dtype=float) for k in "ABCD")
P = control.ss(A, B, C, D)
t0 = time.perf_counter()
K, CL, gam, rcond = control.hinfsyn(P, p["nmeas"], p["ncon"])
t = time.perf_counter() - t0
print(json.dumps({"t": t, "gamma": float(gam), "Ak": np.atleast_2d(K.A).tolist(),
                  "Bk": np.atleast_2d(K.B).tolist(), "Ck": np.atleast_2d(K.C).tolist(),
                  "Dk": np.atleast_2d(K.D).tolist()}))
"""


def random_plant(n):
    """The generator of hinf/examples/random_plants.rs (same LCG; 4 disturbances,
    4 errors, 2 controls, 2 measurements, D11 ≠ 0, D22 ≠ 0, a few unstable modes)."""
    seed = [1234 + n]
    M64 = (1 << 64) - 1

    def r():
        seed[0] = (seed[0] * 6364136223846793005 + 1442695040888963407) & M64
        return (seed[0] >> 11) / float(1 << 53) * 2.0 - 1.0

    nw, nz, nu, ny = 4, 4, 2, 2
    scale = 1.0 / np.sqrt(n)
    # row-major fill order of DMatrix::from_fn is column-major in nalgebra: from_fn(r, c, f)
    # calls f column by column
    A = np.zeros((n, n))
    for j in range(n):
        for i in range(n):
            A[i, j] = r() * scale * 2.0
    amax = max(np.linalg.eigvals(A).real)
    A -= (amax - 0.2) * np.eye(n)

    def fill(rows, cols):
        M = np.zeros((rows, cols))
        for j in range(cols):
            for i in range(rows):
                M[i, j] = r()
        return M

    B = fill(n, nw + nu)
    C = fill(nz + ny, n)
    D = fill(nz + ny, nw + nu)
    D[:nz, :nw] *= 0.2
    return {"A": A, "B": B, "C": C, "D": D, "dt": None, "nmeas": ny, "ncon": nu}


def paper_plants():
    out = []
    for design in ["passenger", "seat", "cog"]:
        f = ROOT / "dist" / "designs" / f"{design}.json"
        if not f.exists():
            print(f"[synthesis] {f} missing: run scripts/build.sh first", file=sys.stderr)
            continue
        v = json.loads(f.read_text())
        for kind in ["continuous", "discrete"]:
            g = v[kind]["generalized_plant"]
            p = {k: np.array(g[k], dtype=float) for k in "ABCD"}
            p["dt"] = g.get("dt")
            p["nmeas"], p["ncon"] = v["nmeas"], v["ncon"]
            out.append((f"{design}_{kind}", p, v[kind]["record"]))
    return out


def to_json(p):
    d = {k: np.asarray(p[k]).tolist() for k in "ABCD"}
    if p.get("dt"):
        d["dt"] = p["dt"]
    d["nmeas"], d["ncon"] = p["nmeas"], p["ncon"]
    return d


def closed_loop(p, K):
    """F_l(P, K) for u = K y (general D22), as (A, B, C, D)."""
    A, B, C, D = p["A"], p["B"], p["C"], p["D"]
    ny, nu = p["nmeas"], p["ncon"]
    n = A.shape[0]
    m1 = B.shape[1] - nu
    p1 = C.shape[0] - ny
    B1, B2 = B[:, :m1], B[:, m1:]
    C1, C2 = C[:p1], C[p1:]
    D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(K[k], dtype=float)) for k in ("A", "B", "C", "D"))
    nk = Ak.shape[0] if Ak.size else 0
    if nk == 0:
        Ak, Bk, Ck = np.zeros((0, 0)), np.zeros((0, ny)), np.zeros((nu, 0))
    S = np.linalg.inv(np.eye(nu) - Dk @ D22)
    Ux, Uk, Uw = S @ Dk @ C2, S @ Ck, S @ Dk @ D21
    Yx, Yk, Yw = C2 + D22 @ Ux, D22 @ Uk, D21 + D22 @ Uw
    Acl = np.block([[A + B2 @ Ux, B2 @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
    Bcl = np.vstack([B1 + B2 @ Uw, Bk @ Yw])
    Ccl = np.hstack([C1 + D12 @ Ux, D12 @ Uk])
    Dcl = D11 + D12 @ Uw
    return Acl, Bcl, Ccl, Dcl


def hinf_norm(p, K):
    """(‖F_l(P,K)‖∞ by slycot.ab13dd, stable?)."""
    try:
        A, B, C, D = closed_loop(p, K)
        disc = bool(p.get("dt"))
        ev = np.linalg.eigvals(A)
        stable = bool(np.max(np.abs(ev)) < 1.0) if disc else bool(np.max(ev.real) < 0.0)
        n, m, pp = A.shape[0], B.shape[1], C.shape[0]
        g, _ = slycot.ab13dd("D" if disc else "C", "I", "S", "D", n, m, pp, A, np.eye(n), B, C, D)
        return float(g), stable
    except Exception as e:  # noqa: BLE001
        return f"ab13dd failed: {e}".splitlines()[0][:80], False


def d22_zero(p):
    q = dict(p)
    D = p["D"].copy()
    ny, nu = p["nmeas"], p["ncon"]
    D[D.shape[0] - ny:, D.shape[1] - nu:] = 0.0
    q["D"] = D
    return q


def sb10(p, g):
    """One slycot sb10fd/sb10dd call at γ = g on the D22 = 0 plant: controller or None."""
    A, B, C, D = p["A"], p["B"], p["C"], p["D"]
    n, m, pp = A.shape[0], B.shape[1], C.shape[0]
    try:
        if p.get("dt"):
            r = slycot.sb10dd(n, m, pp, p["ncon"], p["nmeas"], g, A, B, C, D)
            Ak, Bk, Ck, Dk = r[1:5]
        else:
            Ak, Bk, Ck, Dk, _ = slycot.sb10fd(n, m, pp, p["ncon"], p["nmeas"], g, A, B, C, D)
        return {"A": Ak, "B": Bk, "C": Ck, "D": Dk}
    except Exception:  # noqa: BLE001  (infeasible γ or a numerical failure: both "no")
        return None


def cl_stable(p, K):
    try:
        A = closed_loop(p, K)[0]
        ev = np.linalg.eigvals(A)
        return bool(np.max(np.abs(ev)) < 1.0) if p.get("dt") else bool(np.max(ev.real) < 0.0)
    except Exception:  # noqa: BLE001
        return False


def sb10_bisect(p, g0, rtol=1e-4, budget_s=300.0):
    """Smallest γ at which sb10fd/dd returns a controller that stabilizes the loop *and*
    achieves ‖F_l(P, K)‖∞ ≤ γ(1 + 1e-6) (ab13dd) — the routines alone also "succeed" below γ_opt
    with destabilizing or norm-violating controllers — bracketed from g0; returns
    (γ, K, calls, t, false_successes)."""
    q = d22_zero(p)
    t0 = time.perf_counter()
    calls = 0
    false_ok = 0

    def feasible(g):
        nonlocal calls, false_ok
        calls += 1
        K = sb10(q, g)
        if K is None:
            return None
        if not cl_stable(q, K):
            false_ok += 1
            return None
        nrm, ok = hinf_norm(q, K)
        if not ok or not isinstance(nrm, float) or nrm > g * (1.0 + 1e-6):
            false_ok += 1
            return None
        return K

    lo, hi = 0.9 * g0, 1.1 * g0
    Khi = None
    for _ in range(30):
        Khi = feasible(hi)
        if Khi is not None:
            break
        lo, hi = hi, hi * 2.0
    if Khi is None:
        return None, None, calls, time.perf_counter() - t0, false_ok
    for _ in range(30):
        K = feasible(lo)
        if K is None:
            break
        hi, Khi, lo = lo, K, lo / 2.0
    while (hi - lo) > rtol * hi and time.perf_counter() - t0 < budget_s:
        mid = 0.5 * (lo + hi)
        K = feasible(mid)
        if K is None:
            lo = mid
        else:
            hi, Khi = mid, K
    return hi, Khi, calls, time.perf_counter() - t0, false_ok


def run_ours(binary, f, p, out, hint=None):
    t0 = time.perf_counter()
    extra = ["--gamma-hint", repr(float(hint))] if hint else []
    r = subprocess.run([str(binary), str(f), "--nmeas", str(p["nmeas"]), "--ncon", str(p["ncon"]),
                        *extra, "-o", str(out)], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        return {"error": r.stderr.strip()[-300:], "wall_s": wall}
    res = json.loads(Path(out).read_text())
    return {"wall_s": wall, "elapsed_s": res["elapsed_s"], "gamma_opt": res["gamma_opt"],
            "gamma": res["gamma"], "closed_loop_norm": res["closed_loop_norm"],
            "gamma_tests": len(res["iterations"]), "K": res["controller"]}


def run_hinfsyn(f, timeout):
    try:
        r = subprocess.run([sys.executable, "-c", CHILD, str(f)], capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {timeout:.0f} s"}
    if r.returncode != 0:
        return {"error": (r.stderr.strip().splitlines() or ["?"])[-1][:160]}
    v = json.loads(r.stdout)
    return {"t_s": v["t"], "gamma": v["gamma"],
            "K": {"A": v["Ak"], "B": v["Bk"], "C": v["Ck"], "D": v["Dk"]}}


REUSE = {}


def one(name, p, binary, tmp, timeout, extra=None):
    f = tmp / f"{name}.json"
    f.write_text(json.dumps(to_json(p)))
    row = {"plant": name, "n": int(p["A"].shape[0]), "discrete": bool(p.get("dt")),
           "nmeas": p["nmeas"], "ncon": p["ncon"]}
    if extra:
        row.update(extra)
    print(f"[synthesis] {name} (n = {row['n']}) ours ...", file=sys.stderr, flush=True)
    o = run_ours(binary, f, p, tmp / f"{name}.out.json")
    if "K" in o:
        o["ab13dd_norm"], o["ab13dd_stable"] = hinf_norm(p, o.pop("K"))
    row["ours"] = o
    if row["discrete"]:
        row["hinfsyn"] = {"error": "SB10AD is continuous-time only"}
    else:
        if name in REUSE and REUSE[name][0] == row["n"]:
            row["hinfsyn"] = dict(REUSE[name][1], reused_from_earlier_run=True)
        else:
            print("[synthesis]   control.hinfsyn (SB10AD) ...", file=sys.stderr, flush=True)
            h = run_hinfsyn(f, timeout)
            if "K" in h:
                h["ab13dd_norm"], h["ab13dd_stable"] = hinf_norm(p, h.pop("K"))
            row["hinfsyn"] = h
    g0 = o.get("gamma_opt") or row["hinfsyn"].get("gamma")
    if g0:
        print("[synthesis]   sb10 bisection ...", file=sys.stderr, flush=True)
        g, K, calls, t, false_ok = sb10_bisect(p, g0, budget_s=timeout)
        b = {"gamma": g, "calls": calls, "t_s": t, "successes_with_unstable_loop": false_ok,
             "routine": "sb10dd" if row["discrete"] else "sb10fd"}
        if K is not None:
            b["ab13dd_norm"], b["ab13dd_stable"] = hinf_norm(d22_zero(p), K)
        row["sb10_bisect"] = b
        # ours with the same warm start as that bisection (its first test is at 1.1·g0)
        print("[synthesis]   ours, warm start ...", file=sys.stderr, flush=True)
        ow = run_ours(binary, f, p, tmp / f"{name}.warm.json", hint=1.1 * g0)
        if "K" in ow:
            ow["ab13dd_norm"], ow["ab13dd_stable"] = hinf_norm(p, ow.pop("K"))
        row["ours_warm"] = ow
    return row


def pipeline_once(exe, extra):
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        r = subprocess.run([str(exe), "--resources", f"{d}/x", "--designs", f"{d}/y", *extra],
                           capture_output=True, text=True)
        wall = time.perf_counter() - t0
    text = r.stdout + r.stderr
    m = re.search(r"designs built in ([0-9.]+) s", text)
    # the two phases (builds that print them): the tunings, then the evaluation
    ph = re.search(r"tuned in ([0-9.]+) s, evaluated in ([0-9.]+) s", text)
    iters = {}
    tests = {}
    for line in text.splitlines():
        mm = re.match(r"\s*(\w+)\s+(continuous|discrete)\s+K_w1 =", line)
        if mm:
            key = f"{mm.group(1)}_{mm.group(2)}"
            iters[key] = iters.get(key, 0) + 1
            mt = re.search(r"\((\d+) γ tests\)", line)
            if mt:
                tests[key] = tests.get(key, 0) + int(mt.group(1))
    return {"returncode": r.returncode, "wall_s": wall,
            "printed_s": float(m.group(1)) if m else None,
            "tuning_s": float(ph.group(1)) if ph else None,
            "evaluation_s": float(ph.group(2)) if ph else None, "tuning_iterations": iters,
            "gamma_tests": tests, "output_tail": text.strip().splitlines()[-3:]}


def pipeline(target, reps, baseline=None, label=None, weights=None):
    """The design pipeline `reps` times on all cores and on one thread (`--threads 1`), and
    optionally a baseline binary (an older build) and this build with other weights
    (`--weights FILE`, e.g. the baseline's), interleaved so that drift hits all alike."""
    exe = target / "release" / "suspension-designs"
    runs = {"all_cores": [], "one_thread": [], "baseline": [], "weights_all_cores": [],
            "weights_one_thread": []}
    for _ in range(reps):
        runs["all_cores"].append(pipeline_once(exe, []))
        runs["one_thread"].append(pipeline_once(exe, ["--threads", "1"]))
        if weights:
            runs["weights_all_cores"].append(pipeline_once(exe, ["--weights", str(weights)]))
            runs["weights_one_thread"].append(pipeline_once(exe, ["--weights", str(weights), "--threads", "1"]))
        if baseline:
            runs["baseline"].append(pipeline_once(baseline, []))
    out = {"reps": reps, "cores": os.cpu_count()}
    for k, rs in runs.items():
        if not rs:
            continue
        ts = [r["printed_s"] for r in rs if r["returncode"] == 0 and r["printed_s"] is not None]
        phase = lambda key: [r[key] for r in rs if r["returncode"] == 0 and r.get(key) is not None]
        tu, ev = phase("tuning_s"), phase("evaluation_s")
        out[k] = {"median_s": float(np.median(ts)) if ts else None, "runs_s": ts,
                  "tuning_median_s": float(np.median(tu)) if tu else None,
                  "evaluation_median_s": float(np.median(ev)) if ev else None,
                  "wall_s": [r["wall_s"] for r in rs], "returncodes": [r["returncode"] for r in rs],
                  "tuning_iterations": rs[0]["tuning_iterations"], "gamma_tests": rs[0]["gamma_tests"],
                  "output_tail": rs[0]["output_tail"]}
    if weights:
        out["weights_file"] = str(weights)
        out["weights"] = Path(weights).read_text().strip()
    if baseline:
        out["baseline"]["exe"] = str(baseline)
        out["baseline"]["label"] = label or str(baseline)
    # backwards-compatible keys (the breakdown below)
    out["printed_s"] = out["all_cores"]["median_s"]
    out["tuning_iterations"] = out["all_cores"]["tuning_iterations"]
    return out


def fit(ns, ts):
    ns, ts = np.array(ns, float), np.array(ts, float)
    k, c = np.polyfit(np.log(ns), np.log(ts), 1)
    return float(k)


def fmt_g(v):
    return f"{v:.6g}" if isinstance(v, (int, float)) and v is not None else ("–" if v is None else str(v))


def rel(a, b):
    if not isinstance(a, (int, float)) or not isinstance(b, (int, float)) or a is None or b is None:
        return None
    return abs(a - b) / abs(b)


def cpu_model():
    """The CPU model name and logical CPU count from /proc/cpuinfo, e.g. "2-vCPU AMD EPYC"."""
    try:
        txt = Path("/proc/cpuinfo").read_text()
    except OSError:
        return None
    names = re.findall(r"^model name\s*:\s*(.*)$", txt, re.M)
    return f"{len(names)}-vCPU {names[0].strip()}" if names else None


def render(doc):
    L = []
    w = L.append
    w("## Synthesis")
    w("")
    where = f" on {doc['machine']}" if doc.get("machine") else " on the machine of the *Machine* section of RESULTS.md"
    w(f"Generated by `bench/synthesis.py`{where}, {doc['date']}, git `{doc['git']}`; load average "
      f"before/after: {doc['load_before']} / {doc['load_after']} (2 vCPUs shared with other work: "
      f"wall times are indicative; ratios are from the same run). BLAS single-threaded. "
      f"Raw numbers: [synthesis.json](synthesis.json).")
    w("")
    w("*ours* = `hinfsyn` (γ search to 1e-4 relative: boundary estimates with a bisection fallback, "
      "Riccati equations by the doubling algorithm or the real Schur method, central controller at 1.01·γ_opt, "
      "closed-loop verification), in-process time; *SB10AD* = `control.hinfsyn` (continuous only); "
      "*sb10 bisection* = bisection of γ to 1e-4 with `slycot.sb10fd` (continuous) / "
      "`sb10dd` (discrete) on the plant with D22 = 0 (same γ_opt by loop shifting), a γ counting "
      "as feasible only if the routine returns a controller, the closed loop is stable *and* "
      "‖F_l‖∞ ≤ γ(1+1e-6) by ab13dd (the routines also return destabilizing or norm-violating "
      "controllers, below γ_opt on the random plants, anywhere on the paper plants: column *false ok* "
      "counts those calls); it starts at ±10 % around our γ_opt, so *ours, same warm start* reruns ours "
      "with `--gamma-hint 1.1·γ_opt` (the bisection's first test) for a like-for-like time. "
      "‖·‖ = ‖F_l(P, K)‖∞ of the returned controller recomputed with `slycot.ab13dd` "
      "(\\* = closed loop unstable).")
    if any(r.get("hinfsyn", {}).get("reused_from_earlier_run") for r in doc["rows"]):
        w("")
        w("The SB10AD columns of the random plants are taken from an earlier run on the same plants "
          "(`--reuse-hinfsyn`, reused only where the state count agrees), because they take ~7 minutes; "
          "everything else is from this run.")
    w("")
    w("| plant | n | ours [s] | γ tests | ours γ_opt | ours γ (K) | ‖F_l‖ ab13dd (ours) | SB10AD [s] | SB10AD γ | ‖F_l‖ ab13dd (SB10AD) | ours / SB10AD time | sb10 bisection [s] (calls, false ok) | sb10 γ_opt | ‖F_l‖ ab13dd (sb10) | γ_opt ours vs sb10 | ours, same warm start [s] (γ tests) | ours warm / sb10 bisection time |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in doc["rows"]:
        o, h, b = r["ours"], r.get("hinfsyn", {}), r.get("sb10_bisect", {})
        ow = r.get("ours_warm", {})

        def nrm(x):
            v = x.get("ab13dd_norm")
            if v is None:
                return "–"
            return fmt_g(v) + ("" if x.get("ab13dd_stable") else "\\*")
        ratio = (f"{o['elapsed_s'] / h['t_s']:.2f}×" if "elapsed_s" in o and "t_s" in h else "–")
        ro = rel(o.get("gamma_opt"), b.get("gamma"))
        w(f"| {r['plant']} | {r['n']} | {o.get('elapsed_s', o.get('error', '–')) if 'elapsed_s' not in o else format(o['elapsed_s'], '.3f')} | "
          f"{o.get('gamma_tests', '–')} | {fmt_g(o.get('gamma_opt'))} | {fmt_g(o.get('gamma'))} | {nrm(o)} | "
          f"{format(h['t_s'], '.3f') if 't_s' in h else h.get('error', '–')} | {fmt_g(h.get('gamma'))} | {nrm(h)} | {ratio} | "
          f"{format(b['t_s'], '.2f') if 't_s' in b else '–'} ({b.get('calls', '–')}, {b.get('successes_with_unstable_loop', '–')}) | {fmt_g(b.get('gamma'))} | {nrm(b)} | "
          f"{'–' if ro is None else format(ro, '.1e')} | "
          f"{format(ow['elapsed_s'], '.3f') + ' (' + str(ow.get('gamma_tests')) + ')' if 'elapsed_s' in ow else '–'} | "
          f"{format(ow['elapsed_s'] / b['t_s'], '.2f') + '×' if 'elapsed_s' in ow and 't_s' in b else '–'} |")
    w("")
    s = doc["scaling"]
    w(f"Scaling over the random plants (n = {', '.join(map(str, s['n']))}): fitted exponent of "
      f"t ∝ n^k — ours **k = {s['k_ours']:.2f}**"
      + (f", SB10AD k = {s['k_sb10ad']:.2f}" if s.get("k_sb10ad") is not None else "")
      + (f", sb10fd bisection k = {s['k_sb10fd']:.2f}" if s.get("k_sb10fd") is not None else "")
      + f"; ours per γ test k = {s['k_ours_per_test']:.2f}. O(n³) would be k = 3.")
    w("")
    pl = doc.get("pipeline")
    if not pl:
        return "\n".join(L) + "\n"
    if "all_cores" not in pl:
        w(f"Design pipeline (`suspension-designs --resources /tmp/x --designs /tmp/y`, all six "
          f"designs with the K_w1 tuning): **{pl['printed_s']} s** printed by the binary "
          f"({pl['wall_s']:.1f} s wall); target < 10 s: **{'yes' if (pl['printed_s'] or 1e9) < 10 else 'no'}**.")
        w("")
    else:
        ac, one = pl["all_cores"], pl["one_thread"]
        w(f"Design pipeline (`suspension-designs --resources /tmp/x --designs /tmp/y`: the four "
          f"designs, each tuned in continuous time and then for the 1 ms sampled loop, 1000 N ± 0.5 %, "
          f"then evaluated, with the robustness analysis over loop delays and car parameters), "
          f"time printed by the binary, median of {pl['reps']} interleaved runs on this "
          f"{pl['cores']}-core machine:")
        w("")
        w("| build | threads | median [s] | runs [s] | tunings [s] | evaluation [s] | syntheses | γ tests |")
        w("|---|---|---|---|---|---|---|---|")
        rows = [("this commit", f"all ({pl['cores']})", ac), ("this commit", "1 (`--threads 1`)", one)]
        if pl.get("weights_all_cores"):
            wl = f"this commit, `--weights` `{pl.get('weights')}`"
            rows += [(wl, f"all ({pl['cores']})", pl["weights_all_cores"]), (wl, "1", pl["weights_one_thread"])]
        if pl.get("baseline"):
            rows.append((f"baseline: {pl['baseline'].get('label', pl['baseline'].get('exe'))}",
                         f"all ({pl['cores']})", pl["baseline"]))
        for name, th, r in rows:
            med = r["median_s"]
            fmt = lambda v: "–" if v is None else f"{v:.1f}"
            w(f"| {name} | {th} | **{med}** | {', '.join(f'{t:.1f}' for t in r['runs_s'])} | "
              f"{fmt(r.get('tuning_median_s'))} | {fmt(r.get('evaluation_median_s'))} | "
              f"{sum(r['tuning_iterations'].values())} | {sum(r['gamma_tests'].values()) or '–'} |")
        w("")
    if doc.get("pipeline_breakdown") and "all_cores" not in pl:
        w("| design | tuning syntheses | one synthesis (this run, ours) [s] | syntheses × time [s] |")
        w("|---|---|---|---|")
        tot = 0.0
        for r in doc["pipeline_breakdown"]:
            tot += r["product_s"]
            w(f"| {r['plant']} | {r['iterations']} | {r['one_s']:.3f} | {r['product_s']:.2f} |")
        w(f"| **sum** | | | **{tot:.2f}** |")
        w("")
    return "\n".join(L) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--target", default=os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target")))
    ap.add_argument("--sizes", default="10,25,50,100,200")
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--no-pipeline", action="store_true")
    ap.add_argument("--pipeline-reps", type=int, default=3)
    ap.add_argument("--pipeline-baseline", metavar="EXE",
                    help="also time this suspension-designs binary (an older build) in the same run")
    ap.add_argument("--pipeline-baseline-label", default=None,
                    help="how the baseline is named in the table (default: its path)")
    ap.add_argument("--pipeline-weights", metavar="FILE",
                    help="also time this build with these weights (e.g. the baseline's defaults)")
    ap.add_argument("--pipeline-only", action="store_true",
                    help="only rerun the design pipeline; keep the rest of bench/synthesis.json")
    ap.add_argument("--reuse-hinfsyn", metavar="JSON",
                    help="take the control.hinfsyn (SB10AD) results from an earlier synthesis.json "
                         "instead of rerunning them (they take minutes)")
    a = ap.parse_args()
    target = Path(a.target)
    if a.reuse_hinfsyn:
        for r in json.loads(Path(a.reuse_hinfsyn).read_text())["rows"]:
            if "hinfsyn" in r:
                REUSE[r["plant"]] = (r["n"], r["hinfsyn"])  # the same plant only if n agrees
    if a.pipeline_only:
        doc = json.loads((BENCH / "synthesis.json").read_text())
        doc["pipeline"] = pipeline(target, a.pipeline_reps, a.pipeline_baseline,
                                   a.pipeline_baseline_label, a.pipeline_weights)
        doc["pipeline_date"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        doc.pop("pipeline_breakdown", None)
        (BENCH / "synthesis.json").write_text(json.dumps(doc, indent=1, default=str) + "\n")
        (BENCH / "SYNTHESIS.md").write_text(render(doc))
        print(render(doc))
        subprocess.run([sys.executable, str(BENCH / "run.py"), "--render-only"], cwd=ROOT, check=False)
        return
    binary = target / "release" / "hinfsyn"
    if not binary.exists():
        sys.exit(f"{binary} missing: cargo build --release -p hinf --bin hinfsyn")
    doc = {"date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "git": subprocess.run(["git", "rev-parse", "--short=10", "HEAD"], cwd=ROOT,
                                 capture_output=True, text=True).stdout.strip(),
           "machine": cpu_model(),
           "load_before": " ".join(f"{x:.2f}" for x in os.getloadavg()), "rows": []}
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        for name, p, rec in paper_plants():
            doc["rows"].append(one(name, p, binary, tmp, a.timeout,
                                   {"record_gamma_opt": rec.get("gamma_opt"),
                                    "record_synthesis_seconds": rec.get("synthesis_seconds")}))
        for n in [int(x) for x in a.sizes.split(",") if x]:
            doc["rows"].append(one(f"random_{n}", random_plant(n), binary, tmp, a.timeout))
    rnd = [r for r in doc["rows"] if r["plant"].startswith("random_") and "elapsed_s" in r["ours"]]
    sc = {"n": [r["n"] for r in rnd]}
    sc["k_ours"] = fit(sc["n"], [r["ours"]["elapsed_s"] for r in rnd]) if len(rnd) > 1 else float("nan")
    sc["k_ours_per_test"] = (fit(sc["n"], [r["ours"]["elapsed_s"] / r["ours"]["gamma_tests"] for r in rnd])
                             if len(rnd) > 1 else float("nan"))
    hs = [r for r in rnd if "t_s" in r.get("hinfsyn", {})]
    sc["k_sb10ad"] = fit([r["n"] for r in hs], [r["hinfsyn"]["t_s"] for r in hs]) if len(hs) > 1 else None
    bs = [r for r in rnd if "t_s" in r.get("sb10_bisect", {})]
    sc["k_sb10fd"] = (fit([r["n"] for r in bs], [r["sb10_bisect"]["t_s"] / r["sb10_bisect"]["calls"] for r in bs])
                      if len(bs) > 1 else None)
    doc["scaling"] = sc
    if not a.no_pipeline:
        print("[synthesis] design pipeline ...", file=sys.stderr, flush=True)
        doc["pipeline"] = pipeline(target, a.pipeline_reps, a.pipeline_baseline,
                                   a.pipeline_baseline_label, a.pipeline_weights)
        bd = []
        for r in doc["rows"]:
            it = doc["pipeline"]["tuning_iterations"].get(r["plant"])
            if it and "elapsed_s" in r["ours"]:
                bd.append({"plant": r["plant"], "iterations": it, "one_s": r["ours"]["elapsed_s"],
                           "product_s": it * r["ours"]["elapsed_s"]})
        doc["pipeline_breakdown"] = bd  # (rendered for the old single-run format only)
    doc["load_after"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    (BENCH / "synthesis.json").write_text(json.dumps(doc, indent=1, default=str) + "\n")
    (BENCH / "SYNTHESIS.md").write_text(render(doc))
    print(render(doc))
    subprocess.run([sys.executable, str(BENCH / "run.py"), "--render-only"], cwd=ROOT, check=False)


if __name__ == "__main__":
    main()
