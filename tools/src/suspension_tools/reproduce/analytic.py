"""Stationary statistics of the discrete 1 ms loop in the frequency domain, from its impulse
responses (any configuration, also the passive car, whose plant matrices are not exported).

The loop (plant ZOH-sampled at 1 ms, controller, Jacobi delays) is linear and time-invariant
in the road samples: one run of the monolithic loop with a unit road impulse at each wheel in
turn gives the impulse responses h_wj[k] of every output to the road sample of wheel j; with
the one-sided PSD G(f) of the road samples (the ISO 8608 white road velocity with the design's
first-order low-frequency cut-off, as in the design records' Lyapunov statistics)

    S_y(f) = sum_j |H_j(f)|^2 G(f),   var(y) = int_0^{fs/2} S_y(f) df,

weighted with the analogue ISO 2631-1 Wk |W(j 2 pi f)| as the design records are. It also gives
the scatter of the mean square of a record of length T of our road generator (random phases,
exact amplitudes): only the cross terms between the four independent tracks are random,

    var(MS_T) = (1/T) int G(f)^2 * 2 sum_{i<j} |c_ij(f)|^2 df,  c_ij = sum_w q_w H_wi conj(H_wj),

(q_w the weights of a quadratic form over outputs w; for a single output |c_ij|^2 =
|H_i|^2 |H_j|^2), and for a Gaussian road of the same PSD var(MS_T) = (1/T) int S_y(f)^2 df.
"""
from __future__ import annotations

import numpy as np

from ..ridecomfort import iso2631

from .metrics import BAND
from .sim import DT, SIGNALS, simulate

N0 = 0.1
NFFT = 2 ** 19


def road_model(design_record):
    w = design_record["weights"]
    return {"gd_n0": float(w.get("road_gd_n0", 256e-6)), "speed": float(w.get("speed", 16.6)),
            "cutoff_cycles_per_m": float(w.get("road_cutoff_cycles_per_m", 0.01))}


def paper_road_model(design_record, n_min=0.011):
    """The road of the paper-length runs (ridecomfort.iso8608 road_profile defaults): the ISO 8608
    line G_d(n0) (n0/n)^2 for n >= n_min, nothing below (a hard cut instead of the first-order
    cut-off of the analytic model)."""
    r = road_model(design_record)
    r.pop("cutoff_cycles_per_m")
    r["hard_cut_cycles_per_m"] = n_min
    return r


def road_psd(f, road):
    """One-sided temporal PSD of the road displacement [m^2/Hz] of ``road_model`` or
    ``paper_road_model``."""
    f = np.asarray(f, dtype=float)
    v = road["speed"]
    if "hard_cut_cycles_per_m" in road:
        ok = f >= road["hard_cut_cycles_per_m"] * v
        return np.where(ok, N0 ** 2 * road["gd_n0"] * v / np.where(ok, f, 1.0) ** 2, 0.0)
    nc = road["cutoff_cycles_per_m"]
    return N0 ** 2 * road["gd_n0"] * v / (f ** 2 + (nc * v) ** 2)


def impulse_jobs(n_imp, key, kp3=None, cp3=None, amp=1e-3):
    road = np.zeros((4 * n_imp, 4))
    for j in range(4):
        road[j * n_imp, j] = amp
    return (road, key, kp3, cp3)


def responses(rec, n_imp, amp=1e-3):
    """{output name: (4 wheels, NFFT//2+1) complex} frequency responses, and the tail check."""
    names = [f"{s}.az" for s in SIGNALS] + [f"F{i}" for i in range(1, 5)] + \
        [f"zs{i}" for i in range(1, 5)] + [f"zt{i}" for i in range(1, 5)]
    H, tail = {}, 0.0
    for n in names:
        h = np.stack([rec[n][j * n_imp:(j + 1) * n_imp] for j in range(4)]) / amp
        e = np.sum(h ** 2)
        if e > 0:
            tail = max(tail, float(np.sum(h[:, -n_imp // 10:] ** 2) / e))
        H[n] = np.fft.rfft(h, n=NFFT, axis=1)
    return H, tail


def stationary(H, road, tail=0.0):
    f = np.fft.rfftfreq(NFFT, d=DT)
    df = f[1] - f[0]
    G = road_psd(f, road)
    wk = iso2631.freq_weight(f, "Wk")
    band = (f >= BAND[0]) & (f < BAND[1])

    def integ(x):
        return float(np.trapezoid(x, dx=df))

    def scatter(c_pairs, s_tot):
        """relative std of the RMS of a record of 1 s: (ours, Gaussian); scale by 1/sqrt(T)."""
        var = integ(G ** 2 * 2.0 * sum(np.abs(c) ** 2 for c in c_pairs))
        ms = integ(s_tot)
        return 0.5 * np.sqrt(var) / ms, 0.5 * np.sqrt(integ(s_tot ** 2)) / ms

    def pairs(Hs, q):
        return [sum(qw * Hw[i] * np.conj(Hw[j]) for qw, Hw in zip(q, Hs))
                for i in range(4) for j in range(i + 1, 4)]

    out = {"weighted_rms": {}, "rms": {}, "scatter_1s": {"weighted_rms": {}}, "psd": {"f": f}}
    for s in SIGNALS:
        Hs = H[f"{s}.az"]
        S = np.sum(np.abs(Hs) ** 2, axis=0) * G
        out["rms"][s] = np.sqrt(integ(S))
        Sw = S * wk ** 2
        out["weighted_rms"][s] = np.sqrt(integ(Sw))
        out["scatter_1s"]["weighted_rms"][s] = scatter(pairs([Hs * wk], [1.0]), Sw)
        if s in ("head1", "head2"):
            out[f"psd_{s}_4_7Hz"] = float(np.mean(S[band]))
            out["psd"][s] = S
    SF = [np.sum(np.abs(H[f"F{i}"]) ** 2, axis=0) * G for i in range(1, 5)]
    msF = np.array([integ(x) for x in SF])
    out["rms_force_per_wheel_N"] = [float(x) for x in np.sqrt(msF)]
    out["rms_force_N"] = float(np.sqrt(np.mean(msF)))
    out["psd"]["F"] = np.stack(SF, axis=1)
    out["psd_force_4_7Hz_per_wheel"] = [float(np.mean(x[band])) for x in SF]
    HF = [H[f"F{i}"] for i in range(1, 5)]
    out["scatter_1s"]["rms_force_N"] = scatter(pairs(HF, [0.25] * 4), sum(SF) / 4) if msF.sum() > 0 else (0.0, 0.0)
    for a, b in ((1, 2), (3, 4)):
        cov = integ(np.real(np.sum(H[f"F{a}"] * np.conj(H[f"F{b}"]), axis=0)) * G)
        den = np.sqrt(msF[a - 1] * msF[b - 1])
        out[f"corr_F{a}_F{b}"] = float(cov / den) if den > 0 else None
    out["stroke_rms_m"] = {f"zs{i}": float(np.sqrt(integ(np.sum(np.abs(H[f"zs{i}"]) ** 2, axis=0) * G)))
                           for i in range(1, 5)}
    out["tire_deformation_rms_m"] = {f"zt{i}": float(np.sqrt(integ(np.sum(np.abs(H[f"zt{i}"]) ** 2, axis=0) * G)))
                                     for i in range(1, 5)}
    Szs1 = np.sum(np.abs(H["zs1"]) ** 2, axis=0) * G
    out["scatter_1s"]["stroke_zs1"] = scatter(pairs([H["zs1"]], [1.0]), Szs1)
    # apparent seat-to-head transmissibility for a road input at wheel 1 (Fig. 16)
    out["psd"]["seat_to_head1"] = np.abs(H["head1.az"][0]) / np.maximum(np.abs(H["seat1.az"][0]), 1e-300)
    out["impulse_tail_energy"] = tail
    out["weighted_rms"] = {k: float(v) for k, v in out["weighted_rms"].items()}
    out["rms"] = {k: float(v) for k, v in out["rms"].items()}
    return out


def analyse(paths, configs, road, n_imp=20000, parallel=2, engine="binary", paper_road=None):
    """{name: stationary stats} for configs {name: (key, kp3, cp3)}; with ``paper_road`` also
    the stationary stats on that road under ``["paper_road"]`` (the expectation of the
    paper-length runs)."""
    names = list(configs)
    recs = simulate(paths, [impulse_jobs(n_imp, *configs[n]) for n in names], engine, parallel)
    res = {}
    for n, rec in zip(names, recs):
        H, tail = responses(rec, n_imp)
        res[n] = stationary(H, road, tail)
        if paper_road is not None:
            res[n]["paper_road"] = stationary(H, paper_road, tail)
    return res
