"""Ride-comfort and actuator metrics of one time record (the paper's Figs 11-15, 17-18)."""
from __future__ import annotations

import numpy as np

from ..ridecomfort import iso2631

from .sim import SIGNALS

BAND = (4.0, 7.0)  # Hz, the seated head resonance band of Fig. 14


def _corr(a, b):
    sa, sb = np.std(a), np.std(b)
    if sa == 0.0 or sb == 0.0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def nperseg_for(n):
    """Welch segment: 1024 samples (1 s, about 1 Hz resolution) for a 10 s record (17 averages
    with 50 % overlap), up to 4096 for long records, never longer than the record."""
    return int(min(n, 4096, max(1024, 2 ** int(np.floor(np.log2(max(n // 8, 1)))))))


def record_metrics(rec, discard=1.0, with_series=False):
    """Metrics of a Record after ``discard`` seconds (start-up: the car starts at rest on a
    road that does not start at zero, and the Wk filter's 0.4 Hz high-pass settles)."""
    fs = rec.fs
    n0 = int(round(discard * fs))
    if rec.y.shape[0] - n0 < 256:
        raise ValueError(f"record of {rec.y.shape[0]} samples too short after discarding {discard} s")
    F = rec.F[n0:]
    ms = np.mean(F ** 2, axis=0)
    m = {
        "duration_s": float((rec.y.shape[0] - n0) * rec.dt),
        "rms_force_per_wheel_N": [float(x) for x in np.sqrt(ms)],
        "rms_force_N": float(np.sqrt(np.mean(ms))),
        "weighted_rms": {}, "rms": {},
        "corr_F1_F2": _corr(F[:, 0], F[:, 1]),
        "corr_F3_F4": _corr(F[:, 2], F[:, 3]),
        "stroke_rms_m": {f"zs{i}": float(iso2631.rms(rec[f"zs{i}"][n0:])) for i in range(1, 5)},
        "tire_deformation_rms_m": {f"zt{i}": float(iso2631.rms(rec[f"zt{i}"][n0:])) for i in range(1, 5)},
    }
    for s in SIGNALS:
        x = rec[f"{s}.az"]
        m["weighted_rms"][s] = float(iso2631.weighted_rms(x, fs, "Wk", discard=discard))
        m["rms"][s] = float(iso2631.rms(x[n0:]))
    nps = nperseg_for(rec.y.shape[0] - n0)
    f, p_head = iso2631.welch_psd(rec["head1.az"][n0:], fs, nperseg=nps)
    _, p_head2 = iso2631.welch_psd(rec["head2.az"][n0:], fs, nperseg=nps)
    _, p_f = iso2631.welch_psd(F, fs, nperseg=nps, axis=0)
    m["psd_head1_4_7Hz"] = float(iso2631.band_mean(f, p_head, *BAND))
    m["psd_head2_4_7Hz"] = float(iso2631.band_mean(f, p_head2, *BAND))
    m["psd_force_4_7Hz_per_wheel"] = [float(x) for x in iso2631.band_mean(f, p_f, *BAND, axis=0)]
    if with_series:
        m["_psd"] = {"f": f, "head1": p_head, "head2": p_head2, "F": p_f}
    return m


def add_ratios(by_key, ref="cog"):
    """ratio_to_cog.<signal> for every entry of {key: metrics} (in place)."""
    if ref not in by_key or by_key[ref] is None:
        return
    r = by_key[ref]["weighted_rms"]
    for m in by_key.values():
        if m is not None:
            m["ratio_to_cog"] = {s: m["weighted_rms"][s] / r[s] for s in SIGNALS}


def mean_std(ms):
    """Mean and sample standard deviation over a list of metrics dicts (scalar leaves)."""
    def walk(vals):
        v0 = vals[0]
        if isinstance(v0, dict):
            return {k: walk([v[k] for v in vals]) for k in v0 if not k.startswith("_")}
        if isinstance(v0, list):
            return [walk([v[i] for v in vals]) for i in range(len(v0))]
        if v0 is None:
            return None
        a = np.array(vals, dtype=float)
        return {"mean": float(a.mean()), "std": float(a.std(ddof=1)) if a.size > 1 else 0.0}
    return walk(ms)
