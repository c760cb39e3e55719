"""Ill-conditioned H-infinity problems: `hinfsyn` against SLICOT where SLICOT struggles.

Three kinds of plants, each with a result verified independently of both codes (numpy only):

* **gamma close to gamma_opt**: the controller at gamma = gamma_opt (1 + eps), eps = 1e-6 and
  1e-8, gamma_opt to 1e-10 (`--tol 1e-10 --margin 1+eps`). As gamma approaches gamma_opt,
  I - XY/gamma^2 becomes singular and the central controller gets a pole near infinity
  (|pole| ~ 1e5 at eps = 1e-6, ~ 5e7 at eps = 1e-8).
* **badly scaled states**: the realization T A T^-1, T B, C T^-1 with
  T = diag(logspace(-s, s)), s = 4, 6, 10: the same transfer function, so the same gamma_opt,
  and the controller must work on the unscaled plant.
* **a lightly damped mode no control reaches** (B2 rows zero, B1 rows ~ zeta): the
  Hamiltonians have eigenvalues within zeta*w0 of the imaginary axis (zeta = 1e-3 ... 1e-7,
  w0 = 10 rad/s); below the rank tolerance (zeta = 1e-9) the mode is reported as
  uncontrollable on the axis, a clean error.

The independent check ("direct"): the closed loop F_l(P, K) formed with numpy
(`closed_loop` of test_hinf_slycot), its poles from numpy, and sigma_max(G(jw)) by dense
solves on 3000 log-spaced frequencies plus 0, the poles' moduli and imaginary parts, refined
around the best point; a lower bound of the norm that does not depend on any H-infinity
code. Ours must be stable, within 1e-6 of it, and at most gamma (1 + 1e-6).

What SLICOT does on the same plants (printed with `-s`; measured with slycot 0.7.1, see the
hinf README, "Ill-conditioned problems"): at eps = 1e-8 ab13dd misjudges the closed-loop norm
of our controller by 3.3e-5 and that of sb10fd's controller by 8 %, and sb10fd's own
controller misses gamma by 1.6e-5; on the scaled realizations the sb10fd bisection is off by
0.4-50 % at s = 4 and finds no feasible gamma from s = 6. Those observations are printed,
not asserted (they describe SLICOT, not us).
"""

import json
import subprocess

import numpy as np
import pytest

from .test_hinf_slycot import (
    ab13dd_norm,
    binary,
    closed_loop,
    random_plant,
    slycot_gamma_opt,
)

slycot = pytest.importorskip("slycot")


def run(tmp_path, A, B, C, D, ny, nu, *extra):
    """(result, None) or (None, stderr) from the binary."""
    plant = {"A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": D.tolist()}
    f = tmp_path / "plant.json"
    f.write_text(json.dumps(plant))
    out = tmp_path / "out.json"
    r = subprocess.run(
        [str(binary()), str(f), "--nmeas", str(ny), "--ncon", str(nu), "-o", str(out), *extra],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        assert r.returncode == 2 and "error" in r.stderr, (r.returncode, r.stderr)
        return None, r.stderr
    return json.loads(out.read_text()), None


def direct_norm(Acl, Bcl, Ccl, Dcl):
    """max sigma_max(G(jw)) over a dense grid with local refinement (numpy solves)."""
    n = Acl.shape[0]
    ev = np.linalg.eigvals(Acl)

    def sv(w):
        g = Ccl @ np.linalg.solve(1j * w * np.eye(n) - Acl, Bcl) + Dcl
        return np.linalg.svd(g, compute_uv=False)[0]

    r = np.abs(ev)
    grid = np.concatenate(
        [[0.0], np.abs(ev.imag), r, np.logspace(np.log10(r.min()) - 2, np.log10(r.max()) + 2, 3000)]
    )
    vals = np.array([sv(w) for w in grid])
    k = int(np.argmax(vals))
    best, w = vals[k], grid[k]
    for span in [0.1, 0.01, 1e-3, 1e-4, 1e-5]:
        pts = w * np.linspace(1 - span, 1 + span, 201) if w > 0 else np.linspace(0.0, span, 201)
        v = np.array([sv(x) for x in pts])
        j = int(np.argmax(v))
        if v[j] > best:
            best, w = v[j], pts[j]
    return best, w


def check_verified(A, B, C, D, res, ny, nu):
    """Our controller on (A, B, C, D): stable, norm as reported, at most gamma."""
    Acl, Bcl, Ccl, Dcl = closed_loop(A, B, C, D, res["controller"], ny, nu)
    abscissa = np.linalg.eigvals(Acl).real.max()
    assert abscissa < 0.0, abscissa
    g, _ = direct_norm(Acl, Bcl, Ccl, Dcl)
    assert g <= res["gamma"] * (1 + 1e-6), (g, res["gamma"])
    assert abs(g - res["closed_loop_norm"]) <= 1e-6 * g, (g, res["closed_loop_norm"])
    return abscissa, g, (Acl, Bcl, Ccl, Dcl)


def plant_without_d22(seed, shape):
    A, B, C, D, _ = random_plant(seed, shape)
    D[shape[2] :, shape[1] :] = 0.0  # sb10fd needs D22 = 0
    return A, B, C, D


CLOSE = [((4, 2, 2, 1, 1), 2), ((8, 3, 3, 2, 2), 1), ((12, 3, 3, 1, 2), 1)]


@pytest.mark.parametrize("eps", [1e-6, 1e-8])
@pytest.mark.parametrize("shape,seed", CLOSE)
def test_gamma_close_to_optimum(tmp_path, shape, seed, eps):
    A, B, C, D = plant_without_d22(seed, shape)
    nu, ny = shape[3], shape[4]
    res, err = run(tmp_path, A, B, C, D, ny, nu, "--tol", "1e-10", "--margin", repr(1 + eps))
    assert err is None, err
    assert res["gamma"] == pytest.approx(res["gamma_opt"] * (1 + eps), rel=1e-15)
    kpole = np.abs(np.linalg.eigvals(np.array(res["controller"]["A"]))).max()
    _, g, cl = check_verified(A, B, C, D, res, ny, nu)
    g13, _ = ab13dd_norm(*cl, False)
    line = (
        f"{shape} seed {seed} eps {eps:g}: gamma {res['gamma']:.12g}, |controller pole| up to "
        f"{kpole:.1e}; ours {res['closed_loop_norm']:.12g}, direct {g:.12g}, ab13dd {g13:.12g}"
    )
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    try:
        Ak, Bk, Ck, Dk = slycot.sb10fd(n, m, p, nu, ny, res["gamma"], A, B, C, D)[:4]
        K = {"A": np.atleast_2d(Ak), "B": np.atleast_2d(Bk), "C": np.atleast_2d(Ck), "D": np.atleast_2d(Dk)}
        cls = closed_loop(A, B, C, D, K, ny, nu)
        gs, _ = direct_norm(*cls)
        gs13, _ = ab13dd_norm(*cls, False)
        line += f"; sb10fd's controller: direct {gs:.12g}, ab13dd {gs13:.12g}"
    except Exception as e:  # noqa: BLE001 - SLICOT's failure is the observation
        line += f"; sb10fd: {str(e).splitlines()[0][:80]}"
    print(line)


SCALED = [((6, 2, 2, 1, 1), 3), ((10, 4, 4, 2, 2), 4), ((12, 3, 3, 1, 2), 7)]


def scaled(A, B, C, D, span):
    t = np.logspace(-span, span, A.shape[0])
    return t[:, None] * A / t[None, :], t[:, None] * B, C / t[None, :], D


@pytest.mark.parametrize("span", [4, 6, 8, 10])
@pytest.mark.parametrize("shape,seed", SCALED)
def test_badly_scaled_states(tmp_path, shape, seed, span):
    A, B, C, D = plant_without_d22(seed, shape)
    nu, ny = shape[3], shape[4]
    ref, err = run(tmp_path, A, B, C, D, ny, nu)
    assert err is None, err
    As, Bs, Cs, Ds = scaled(A, B, C, D, span)
    res, err = run(tmp_path, As, Bs, Cs, Ds, ny, nu)
    if res is None:
        # never a silent bad controller: the verification refuses it, with its reason
        assert "verification failed" in err, err
        print(f"{shape} seed {seed} 1e±{span}: refused: {err.strip()}")
        return
    rel = abs(res["gamma_opt"] / ref["gamma_opt"] - 1)
    # both within the search tolerance (1e-4) of the optimum
    assert rel <= 1e-4, (res["gamma_opt"], ref["gamma_opt"])
    # the controller of the scaled realization on the unscaled plant
    check_verified(A, B, C, D, res, ny, nu)
    try:
        gs = slycot_gamma_opt(As, Bs, Cs, Ds, nu, ny, res["gamma_opt"], False, rtol=1e-6)
        sly = f"sb10fd bisection {gs:.8g}"
    except AssertionError:
        sly = "sb10fd bisection: no feasible gamma"
    print(
        f"{shape} seed {seed} 1e±{span}: gamma_opt ours {res['gamma_opt']:.8g} "
        f"(unscaled {ref['gamma_opt']:.8g}, rel {rel:.1e}), gamma {res['gamma']:.8g}; {sly}"
    )


def lightly_damped(seed, zeta, w0=10.0, shape=(6, 2, 2, 1, 1)):
    """A random plant plus the mode -zeta*w0 +- j w0 that u cannot reach (B2 rows 0) and w
    reaches through B1 rows ~ zeta (so its peak, and gamma_opt, stay moderate)."""
    n, nw, nz, nu, ny = shape
    rng = np.random.default_rng(seed)
    A, B, C, D = plant_without_d22(seed, shape)
    D[:nz, :nw] = 0.0
    Ab = np.zeros((n + 2, n + 2))
    Ab[:n, :n] = A
    Ab[n:, n:] = [[-zeta * w0, w0], [-w0, -zeta * w0]]
    Bm = rng.standard_normal((2, nw + nu))
    Bm[:, :nw] *= 10 * zeta
    Bm[:, nw:] = 0.0
    Cm = rng.standard_normal((nz + ny, 2))
    return Ab, np.vstack([B, Bm]), np.hstack([C, Cm]), D


@pytest.mark.parametrize("zeta", [1e-3, 1e-5, 1e-7, 1e-9])
@pytest.mark.parametrize("seed", [1, 2])
def test_lightly_damped_uncontrollable_mode(tmp_path, seed, zeta):
    A, B, C, D = lightly_damped(seed, zeta)
    res, err = run(tmp_path, A, B, C, D, 1, 1)
    if zeta < 1e-8:
        # |Re| = 1e-8 is below the PBH test's relative tolerance (Options::rank_tol 1e-9 of
        # the matrix scale): reported as an uncontrollable mode on the axis
        assert res is None and "not stabilizable" in err, (res, err)
        return
    assert err is None, err
    g_ref = slycot_gamma_opt(A, B, C, D, 1, 1, res["gamma_opt"], False)
    assert abs(res["gamma_opt"] - g_ref) <= 1e-3 * g_ref, (res["gamma_opt"], g_ref)
    abscissa, g, _ = check_verified(A, B, C, D, res, 1, 1)
    # the mode stays in the loop, as lightly damped as it was
    assert abscissa == pytest.approx(-zeta * 10.0, rel=1e-3)
    print(f"seed {seed} zeta {zeta:g}: gamma_opt ours {res['gamma_opt']:.8g} sb10fd {g_ref:.8g}; norm {g:.10g}")
