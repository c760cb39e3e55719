"""Cross-check of the Rust `hinfsyn` binary (hinf) against SLICOT via slycot.

For >= 50 random plants with D11 != 0 and D22 != 0 (fixed seeds):

* gamma_opt from our binary must agree within 1e-3 (relative) with a bisection on the
  feasibility of slycot.sb10fd (continuous) / sb10dd (discrete) at fixed gamma.  SB10FD
  and SB10DD require D22 = 0; gamma_opt does not depend on D22 (loop shifting
  K = K0 (I + D22 K0)^-1), so the reference is computed with D22 zeroed while our run
  keeps D22.
* The closed loop F_l(P, K) with OUR controller is formed here with numpy (independent of
  the Rust code); it must be stable and its H-infinity norm from slycot.ab13dd must agree
  with our reported closed_loop_norm within 1e-6 (relative), and be <= gamma (1 + 1e-6).

sb10ad's reported gamma is deliberately not used as a reference; the sb10fd/sb10dd
feasibility oracle is 'returns a controller that stabilises with norm < gamma' (see
slycot_feasible for why the exception alone is not enough).

Binary: $HINFSYN_BIN, default <repo>/target/release/hinfsyn (or
$CARGO_TARGET_DIR/release/hinfsyn); built with cargo if missing.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

slycot = pytest.importorskip("slycot")

REPO = Path(__file__).resolve().parents[2]


def _binary():
    env = os.environ.get("HINFSYN_BIN")
    if env:
        return Path(env)
    tdir = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    if not tdir.is_absolute():
        tdir = REPO / tdir
    b = tdir / "release" / "hinfsyn"
    if not b.exists():
        subprocess.run(
            ["cargo", "build", "-p", "hinf", "--release", "--bin", "hinfsyn"],
            cwd=REPO,
            check=True,
        )
    return b


BIN = None


def binary():
    global BIN
    if BIN is None:
        BIN = _binary()
        assert BIN.exists(), f"hinfsyn binary not found at {BIN}"
    return BIN


# (n, nw, nz, nu, ny)
SHAPES = [
    (2, 2, 2, 1, 1),
    (3, 2, 2, 1, 1),
    (4, 3, 2, 1, 2),
    (5, 3, 3, 2, 1),
    (6, 2, 3, 1, 1),
    (7, 4, 3, 2, 2),
    (8, 3, 4, 2, 2),
    (9, 2, 2, 1, 1),
    (10, 4, 4, 2, 2),
    (12, 3, 3, 1, 2),
    (12, 5, 4, 2, 3),
]
CONT_CASES = [(seed, SHAPES[seed % len(SHAPES)]) for seed in range(55)]
DISC_CASES = [(1000 + seed, SHAPES[seed % 6]) for seed in range(8)]


def random_plant(seed, shape, discrete=False):
    n, nw, nz, nu, ny = shape
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    ev = np.linalg.eigvals(A)
    # keep a few unstable modes but avoid extreme growth rates
    A = A - (np.max(ev.real) - 0.5 * rng.uniform()) * np.eye(n)
    B = rng.standard_normal((n, nw + nu))
    C = rng.standard_normal((nz + ny, n))
    D = rng.standard_normal((nz + ny, nw + nu))
    D[:nz, :nw] *= 0.3  # D11 != 0
    D[nz:, nw:] *= 0.5  # D22 != 0
    dt = None
    if discrete:
        dt = 0.1
        # zero-order hold via the matrix exponential of [A B; 0 0] dt
        from scipy.linalg import expm

        M = np.zeros((n + nw + nu, n + nw + nu))
        M[:n, :n] = A
        M[:n, n:] = B
        E = expm(M * dt)
        A, B = E[:n, :n], E[:n, n:]
    return A, B, C, D, dt


def run_ours(tmp_path, A, B, C, D, dt, ny, nu, extra=()):
    plant = {"A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": D.tolist()}
    if dt is not None:
        plant["dt"] = dt
    f = tmp_path / "plant.json"
    f.write_text(json.dumps(plant))
    out = tmp_path / "out.json"
    r = subprocess.run(
        [str(binary()), str(f), "--nmeas", str(ny), "--ncon", str(nu), "-o", str(out),
         *extra],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text())


def slycot_feasible(A, B, C, D, nu, ny, gamma, discrete):
    """gamma is feasible iff SB10FD/SB10DD return a controller (no exception) AND that
    controller stabilises the loop with ||F_l(P0, K)|| < gamma (checked with numpy and
    AB13DD).  Measured: for D11 != 0 SB10FD sometimes returns without error below
    gamma_opt with a controller that does NOT stabilise the loop (e.g. seed 0: returns at
    gamma = 2.7 with a closed-loop pole at +1.46 while gamma_opt ~ 10.10), so the
    exception alone is not a usable feasibility oracle."""
    n = A.shape[0]
    m = B.shape[1]
    p = C.shape[0]
    D0 = D.copy()
    D0[p - ny :, m - nu :] = 0.0  # SB10FD/SB10DD need D22 = 0; gamma_opt is D22-independent
    try:
        if discrete:
            Ak, Bk, Ck, Dk = slycot.sb10dd(n, m, p, nu, ny, gamma, A, B, C, D0)[1:5]
        else:
            Ak, Bk, Ck, Dk = slycot.sb10fd(n, m, p, nu, ny, gamma, A, B, C, D0)[:4]
    except Exception:
        return False
    K = {"A": np.atleast_2d(Ak), "B": np.atleast_2d(Bk), "C": np.atleast_2d(Ck), "D": np.atleast_2d(Dk)}
    Acl, Bcl, Ccl, Dcl = closed_loop(A, B, C, D0, K, ny, nu)
    ev = np.linalg.eigvals(Acl)
    if discrete:
        if np.max(np.abs(ev)) >= 1.0:
            return False
    elif np.max(ev.real) >= 0.0:
        return False
    g, _ = ab13dd_norm(Acl, Bcl, Ccl, Dcl, discrete)
    return g < gamma


def slycot_gamma_opt(A, B, C, D, nu, ny, hint, discrete, rtol=1e-7):
    hi = hint * 1.5
    k = 0
    while not slycot_feasible(A, B, C, D, nu, ny, hi, discrete):
        hi *= 2.0
        k += 1
        assert k < 40, "no feasible gamma found with slycot"
    lo = 0.0
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if slycot_feasible(A, B, C, D, nu, ny, mid, discrete):
            hi = mid
        else:
            lo = mid
    return hi


def closed_loop(A, B, C, D, K, ny, nu):
    """Lower LFT F_l(P, K) formed with numpy only."""
    n = A.shape[0]
    m = B.shape[1]
    p = C.shape[0]
    nw, nz = m - nu, p - ny
    B1, B2 = B[:, :nw], B[:, nw:]
    C1, C2 = C[:nz, :], C[nz:, :]
    D11, D12 = D[:nz, :nw], D[:nz, nw:]
    D21, D22 = D[nz:, :nw], D[nz:, nw:]
    nk = len(K["A"])
    Ak = np.array(K["A"], dtype=float).reshape(nk, nk)
    Bk = np.array(K["B"], dtype=float).reshape(nk, ny)
    Ck = np.array(K["C"], dtype=float).reshape(nu, nk)
    Dk = np.array(K["D"], dtype=float).reshape(nu, ny)
    # [I -Dk; -D22 I] [u; y] = [0 Ck 0; C2 0 D21] [x; xk; w]
    M = np.block([[np.eye(nu), -Dk], [-D22, np.eye(ny)]])
    R = np.block(
        [
            [np.zeros((nu, n)), Ck, np.zeros((nu, nw))],
            [C2, np.zeros((ny, nk)), D21],
        ]
    )
    S = np.linalg.solve(M, R)
    U, Y = S[:nu], S[nu:]
    Acl = np.block([[A, np.zeros((n, nk))], [np.zeros((nk, n)), Ak]])
    Acl = Acl + np.vstack([B2, np.zeros((nk, nu))]) @ U[:, : n + nk]
    Acl = Acl + np.vstack([np.zeros((n, ny)), Bk]) @ Y[:, : n + nk]
    Bcl = np.vstack([B1, np.zeros((nk, nw))])
    Bcl = Bcl + np.vstack([B2, np.zeros((nk, nu))]) @ U[:, n + nk :]
    Bcl = Bcl + np.vstack([np.zeros((n, ny)), Bk]) @ Y[:, n + nk :]
    Ccl = np.hstack([C1, np.zeros((nz, nk))]) + D12 @ U[:, : n + nk]
    Dcl = D11 + D12 @ U[:, n + nk :]
    return Acl, Bcl, Ccl, Dcl


def ab13dd_norm(Acl, Bcl, Ccl, Dcl, discrete):
    n = Acl.shape[0]
    m = Bcl.shape[1]
    p = Ccl.shape[0]
    gpeak, fpeak = slycot.ab13dd(
        "D" if discrete else "C", "I", "S", "D", n, m, p, Acl, np.eye(n), Bcl, Ccl, Dcl, tol=1e-12
    )
    return gpeak, fpeak


def check_case(tmp_path, seed, shape, discrete):
    n, nw, nz, nu, ny = shape
    A, B, C, D, dt = random_plant(seed, shape, discrete)
    res = run_ours(tmp_path, A, B, C, D, dt, ny, nu)
    g_ours = res["gamma_opt"]
    g_ref = slycot_gamma_opt(A, B, C, D, nu, ny, g_ours, discrete)
    rel = abs(g_ours - g_ref) / g_ref
    print(f"seed={seed} shape={shape} gamma_opt ours={g_ours:.8g} slycot={g_ref:.8g} rel={rel:.2e}")
    assert rel < 1e-3, (g_ours, g_ref)

    K = res["controller"]
    if discrete:
        assert K.get("dt") == pytest.approx(dt)
    Acl, Bcl, Ccl, Dcl = closed_loop(A, B, C, D, K, ny, nu)
    ev = np.linalg.eigvals(Acl)
    if discrete:
        assert np.max(np.abs(ev)) < 1.0
    else:
        assert np.max(ev.real) < 0.0
    gcl, _ = ab13dd_norm(Acl, Bcl, Ccl, Dcl, discrete)
    relc = abs(gcl - res["closed_loop_norm"]) / gcl
    print(f"   closed loop ab13dd={gcl:.10g} ours={res['closed_loop_norm']:.10g} rel={relc:.2e}")
    assert relc < 1e-6, (gcl, res["closed_loop_norm"])
    assert gcl <= res["gamma"] * (1 + 1e-6)
    # no controller can beat the optimum (catches over-estimated gamma_opt on either side)
    assert gcl >= g_ref * (1 - 1e-4), (gcl, g_ref)


@pytest.mark.parametrize("seed,shape", CONT_CASES)
def test_continuous_random(tmp_path, seed, shape):
    check_case(tmp_path, seed, shape, discrete=False)


@pytest.mark.parametrize("seed,shape", DISC_CASES)
def test_discrete_random(tmp_path, seed, shape):
    check_case(tmp_path, seed, shape, discrete=True)


def test_active_suspension_example(tmp_path):
    """The MATLAB example plant (tests/python/hinf_matlab_example.py) through the binary."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "hinf_matlab_example", Path(__file__).with_name("hinf_matlab_example.py")
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    A, B, C, D = mod.qcaric(0.01)
    res = run_ours(tmp_path, A, B, C, D, None, 2, 1)
    assert abs(res["gamma_opt"] - 0.94) < 0.03 * 0.94
    g_ref = slycot_gamma_opt(A, B, C, D, 1, 2, res["gamma_opt"], False)
    assert abs(res["gamma_opt"] - g_ref) / g_ref < 1e-3


@pytest.mark.parametrize("size", ["29", "51"])
def test_full_car_plant(tmp_path, size):
    """29- and 51-state full-vehicle plants in SI units (hinf/tests/full_car.rs),
    printed by the `full_car` example: gamma_opt vs slycot bisection and the closed-loop
    norm."""
    exe = binary().parent / "examples" / "full_car"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "-p", "hinf", "--release", "--example", "full_car"],
            cwd=REPO,
            check=True,
        )
    p = json.loads(
        subprocess.run([str(exe), "0.3", size], capture_output=True, text=True, check=True).stdout
    )
    A, B, C, D = (np.array(p[k], dtype=float) for k in "ABCD")
    ny, nu = p["nmeas"], p["ncon"]
    res = run_ours(tmp_path, A, B, C, D, None, ny, nu)
    g_ref = slycot_gamma_opt(A, B, C, D, nu, ny, res["gamma_opt"], False)
    assert A.shape[0] == int(size)
    print(f"full car ({size} states) gamma_opt ours={res['gamma_opt']:.8g} slycot={g_ref:.8g}")
    assert abs(res["gamma_opt"] - g_ref) / g_ref < 1e-3
    Acl, Bcl, Ccl, Dcl = closed_loop(A, B, C, D, res["controller"], ny, nu)
    assert np.max(np.linalg.eigvals(Acl).real) < 0
    gcl, _ = ab13dd_norm(Acl, Bcl, Ccl, Dcl, False)
    print(f"full car closed loop ab13dd={gcl:.10g} ours={res['closed_loop_norm']:.10g}")
    assert abs(gcl - res["closed_loop_norm"]) / gcl < 1e-6


def test_random_200_where_the_slycot_bisection_ends_high(tmp_path):
    """The 200-state random plant of bench/synthesis.py (`random_200`), where the sb10fd
    bisection of the benchmark ends 2.3e-3 above our gamma_opt: between the two, SB10FD's
    controllers fail the oracle's check (stable, norm below gamma). The bisection of this
    file (to 1e-4) either agrees with ours to 1e-3, or ends above it; then our controller at
    a gamma halfway between the two stabilises the loop with an ab13dd norm below the
    bisection's gamma_opt, which is therefore not optimal, and ours is the closer one."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_synthesis", REPO / "bench" / "synthesis.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    p = bench.random_plant(200)
    A, B, C, D = (np.asarray(p[k], dtype=float) for k in "ABCD")
    g_ours = run_ours(tmp_path, A, B, C, D, None, 2, 2)["gamma_opt"]
    g_ref = slycot_gamma_opt(A, B, C, D, 2, 2, g_ours, False, rtol=1e-4)
    print(f"random_200 gamma_opt ours={g_ours:.8g} slycot bisection={g_ref:.8g}")
    assert g_ref >= g_ours * (1 - 1e-3), (g_ours, g_ref)
    if g_ref <= g_ours * (1 + 1e-3):
        return
    margin = 1 + 0.5 * (g_ref / g_ours - 1)
    res = run_ours(tmp_path, A, B, C, D, None, 2, 2, extra=("--margin", f"{margin:.12g}"))
    Acl, Bcl, Ccl, Dcl = closed_loop(A, B, C, D, res["controller"], 2, 2)
    assert np.max(np.linalg.eigvals(Acl).real) < 0
    gcl, _ = ab13dd_norm(Acl, Bcl, Ccl, Dcl, False)
    print(f"   ours at {margin:.6f} gamma_opt: gamma {res['gamma']:.8g}, ab13dd {gcl:.8g}")
    assert gcl <= res["gamma"] * (1 + 1e-6)
    assert gcl < g_ref, (gcl, g_ref)
