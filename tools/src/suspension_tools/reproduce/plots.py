"""PNG figures of the paper's Figs 11-18 (matplotlib, Agg backend)."""
from __future__ import annotations

import numpy as np

from .sim import LABEL, RUNS, SIGNALS, SUBJECTS

COLORS = {"passive": "0.6", "cog": "tab:blue", "seat": "tab:green", "passenger": "tab:red", "occupants": "tab:brown",
          "nominal": "k", "subject1": "tab:orange", "subject2": "tab:purple", "subject3": "tab:cyan"}
FILES = {
    11: "fig11_time_histories.png", 12: "fig12_forces.png", 13: "fig13_lissajous.png",
    14: "fig14_psd.png", 15: "fig15_rms_ratio.png", 16: "fig16_seat_to_head.png",
    17: "fig17_psd_subjects.png", 18: "fig18_rms_subjects.png",
    19: "fig19_occupants_tradeoff.png",
}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _window(rec, span=3.0, start=5.0):
    t = rec.t
    t0 = min(start, max(t[0], t[-1] - span))
    sel = (t >= t0) & (t <= t0 + span)
    return sel


def make_all(out_dir, results, series):
    plt = _plt()
    td, rob, freq = series["td"], series["rob"], series["freq"]
    tm, rm = series["td_metrics"], series["rob_metrics"]
    written = []

    def save(fig, n):
        p = out_dir / FILES[n]
        fig.tight_layout()
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)

    # Fig. 11: vertical accelerations (body/CoG and passenger 1's head), 3 s
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for key, _, lab in RUNS:
        r = td[key]
        sel = _window(r)
        for a, sig in zip(ax, ("cog.az", "head1.az")):
            a.plot(r.t[sel], r[sig][sel], color=COLORS[key], lw=1.0 if key != "passive" else 0.8, label=lab)
    ax[0].set_ylabel("vehicle body (CoG) z̈ [m/s²]")
    ax[1].set_ylabel("passenger 1 head z̈ [m/s²]")
    ax[1].set_xlabel("t [s]")
    ax[0].legend(ncol=4, fontsize=8)
    ax[0].set_title("Fig. 11  vertical accelerations (fmpy co-simulation, ISO 8608 C, 16.6 m/s)")
    save(fig, 11)

    # Fig. 12: actuator forces of the four wheels
    fig, ax = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
    for key, _, lab in RUNS[1:]:
        r = td[key]
        sel = _window(r)
        for i in range(4):
            ax.flat[i].plot(r.t[sel], r[f"F{i + 1}"][sel], color=COLORS[key], lw=1.0, label=lab)
    for i, name in enumerate(("front left", "front right", "rear left", "rear right")):
        ax.flat[i].set_title(f"F{i + 1} ({name})", fontsize=9)
        ax.flat[i].set_ylabel("force [N]")
    ax[1, 0].set_xlabel("t [s]")
    ax[1, 1].set_xlabel("t [s]")
    ax.flat[0].legend(fontsize=8)
    fig.suptitle("Fig. 12  actuating forces")
    save(fig, 12)

    # Fig. 13: Lissajous figures, lateral vs vertical acceleration, passenger 1, seen from the front
    fig, ax = plt.subplots(1, 3, figsize=(12, 4.3))
    for key, _, lab in RUNS:
        r = td[key]
        sel = _window(r)
        for a, part in zip(ax, ("seat1", "body1", "head1")):
            a.plot(r[f"{part}.ay"][sel], r[f"{part}.az"][sel], color=COLORS[key], lw=0.6, label=lab)
    for a, title in zip(ax, ("(a) seat", "(b) body", "(c) head")):
        a.set_title(f"{title} of passenger 1", fontsize=9)
        a.set_xlabel("lateral ÿ [m/s²]")
        a.set_ylabel("vertical z̈ [m/s²]")
        a.axhline(0, color="0.85", lw=0.5)
        a.axvline(0, color="0.85", lw=0.5)
    ax[0].legend(fontsize=7)
    fig.suptitle("Fig. 13  Lissajous figures (seen from the front)")
    save(fig, 13)

    # Fig. 14: PSD of head 1 vertical acceleration and of the forces
    fig, ax = plt.subplots(1, 3, figsize=(13, 4.3))
    for key, _, lab in RUNS:
        p = tm[key]["_psd"]
        fa = freq[key]["psd"]
        ax[0].semilogy(p["f"], p["head1"], color=COLORS[key], lw=1.2, label=f"{lab} (10 s, Welch)")
        ax[0].semilogy(fa["f"][::16], fa["head1"][::16], color=COLORS[key], lw=0.8, ls="--")
        if key != "passive":
            for i, a in ((0, ax[1]), (1, ax[2])):
                a.semilogy(p["f"], p["F"][:, i], color=COLORS[key], lw=1.2, label=lab)
                a.semilogy(fa["f"][::16], fa["F"][::16, i], color=COLORS[key], lw=0.8, ls="--")
    for a, yl in zip(ax, ("head 1 z̈ PSD [(m/s²)²/Hz]", "F1 PSD [N²/Hz]", "F2 PSD [N²/Hz]")):
        a.set_xlim(0, 20)
        a.axvspan(4, 7, color="0.92")
        a.set_xlabel("f [Hz]")
        a.set_ylabel(yl)
    ax[0].set_ylim(1e-6, None)
    for i, a in ((0, ax[1]), (1, ax[2])):
        vals = [tm[k]["_psd"]["F"][(tm[k]["_psd"]["f"] > 0.3) & (tm[k]["_psd"]["f"] <= 20), i] for k, _, _ in RUNS[1:]]
        hi = max(float(np.max(v)) for v in vals)
        lo = max(min(float(np.min(v)) for v in vals), hi * 1e-8)
        if hi > 0:
            a.set_ylim(lo / 3, hi * 5)
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    fig.suptitle("Fig. 14  power spectral densities (solid: 10 s co-simulation; dashed: stationary, analytic)")
    save(fig, 14)

    # Fig. 15: weighted RMS ratios to the Vehicle CoG design
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.3), sharey=True)
    x = np.arange(len(SIGNALS))
    keys = [k for k, _, _ in RUNS]
    wdt = 0.8 / len(keys)
    for a, which, title in ((ax[0], "time_domain", "10 s co-simulation"), (ax[1], "analytic", "stationary (analytic)")):
        for j, key in enumerate(keys):
            d = results["designs"][key][which]
            if d is None or "ratio_to_cog" not in d:
                continue
            a.bar(x + (j - (len(keys) - 1) / 2) * wdt, [d["ratio_to_cog"][s] for s in SIGNALS], wdt,
                  color=COLORS[key], label=LABEL[key])
        a.axhline(1.0, color="k", lw=0.6)
        a.set_xticks(x, SIGNALS)
        a.set_title(title, fontsize=9)
        a.set_ylim(0.0, None)
    ax[0].set_ylabel("Wk-weighted RMS / Vehicle CoG design")
    ax[0].legend(fontsize=7)
    fig.suptitle("Fig. 15  ISO 2631-1 weighted RMS of vertical accelerations, ratio to the Vehicle CoG design")
    save(fig, 15)

    # Fig. 16: seat-to-head vertical transmissibility of the subjects
    fig, ax = plt.subplots(figsize=(7, 4.3))
    for s in SUBJECTS:
        fr = freq["passive"] if s == "nominal" else None
        key = "passenger" if s == "nominal" else f"passenger/{s}"
        fr = freq[key]
        f = fr["psd"]["f"]
        sel = (f > 0.5) & (f < 20)
        ax.plot(f[sel], fr["psd"]["seat_to_head1"][sel], color=COLORS[s], label=f"{s} (kp3 {SUBJECTS[s][0]:g}, cp3 {SUBJECTS[s][1]:g})")
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel("|head 1 z̈ / seat 1 z̈|")
    ax.set_title("Fig. 16  seat-to-head vertical transmissibility, passenger 1\n"
                 "(ratio of the responses to a road input at wheel 1, Passenger design loop)", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, 16)

    # Fig. 17: head 1 PSD per subject (Passenger design)
    fig, ax = plt.subplots(figsize=(7, 4.3))
    for s in SUBJECTS:
        p = rm[s]["_psd"]
        key = "passenger" if s == "nominal" else f"passenger/{s}"
        fa = freq[key]["psd"]
        ax.semilogy(p["f"], p["head1"], color=COLORS[s], lw=1.2, label=f"{s} (10 s)")
        ax.semilogy(fa["f"][::16], fa["head1"][::16], color=COLORS[s], lw=0.8, ls="--")
    ax.set_xlim(0, 20)
    ax.set_ylim(1e-6, None)
    ax.axvspan(4, 7, color="0.92")
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel("head 1 z̈ PSD [(m/s²)²/Hz]")
    ax.set_title("Fig. 17  PSD of passenger 1's head, Passenger design (dashed: analytic)", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, 17)

    # Fig. 18: head 1 weighted RMS per subject
    fig, ax = plt.subplots(figsize=(7, 4.3))
    subs = list(SUBJECTS)
    x = np.arange(len(subs))
    rb = results["robustness"]
    ax.bar(x - 0.2, [rb[s]["head1_weighted_rms"] for s in subs], 0.4, color="tab:red", label="10 s co-simulation")
    ax.bar(x + 0.2, [rb[s]["head1_weighted_rms_analytic"] for s in subs], 0.4, color="tab:pink", label="stationary (analytic)")
    ax.set_xticks(x, subs)
    ax.set_ylabel("head 1 Wk-weighted RMS [m/s²]")
    ax.set_title("Fig. 18  passenger 1's head, Passenger design, per subject", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, 18)

    # Fig. 19 (not in the paper): head 1 against head 2, the Occupants design's trade-off curve
    # with every design marked (analytic, at each design's RMS force)
    occ = results.get("occupants") or {}
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    pts = occ.get("tradeoff") or []
    if pts:
        ax.plot([p["head1"] for p in pts], [p["head2"] for p in pts], "-o", color=COLORS["occupants"], ms=4,
                lw=1.0, label="Occupants, weights (cos θ, sin θ)")
        for p in pts[::3]:
            ax.annotate(f"{p['angle_deg']:.0f}°", (p["head1"], p["head2"]), fontsize=7, xytext=(4, 4),
                        textcoords="offset points")
    for key, _, lab in RUNS:
        m = (occ.get("designs") or {}).get(key)
        if key == "passive":
            w = results["designs"]["passive"]["analytic"]["weighted_rms"]
            m = {"head1": w["head1"], "head2": w["head2"]}
        if m:
            ax.plot(m["head1"], m["head2"], "s", color=COLORS[key], ms=8, label=lab)
    ax.set_xlabel("head 1 (front left) Wk-weighted RMS [m/s²]")
    ax.set_ylabel("head 2 (front right) Wk-weighted RMS [m/s²]")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 19  both front heads at 1000 N RMS force (analytic, 1 ms loop)")
    save(fig, 19)
    return written
