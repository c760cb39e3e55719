"""Tables (terminal and Markdown), the paper's claims checked with our numbers, index.md."""
from __future__ import annotations

import json

import numpy as np

from .sim import DESIGNS, LABEL, PAPER, RUNS, SIGNALS, SUBJECTS

EQUAL_FORCE_TOL = 0.05  # forces within +-5 % of each other count as "equal force"

# Number formats of the human-readable tables and texts (results.json keeps full precision):
# Wk-weighted RMS accelerations with 4 significant digits, ratios with 3 decimals, forces in
# whole newtons, PSD band means in scientific notation with 3 significant digits.
WRMS = "4s"
PSD = ".2e"


def _fmt1(x, fmt):
    """One number; the format "Ns" means N significant digits, in fixed notation when the
    number's magnitude is between 1e-3 and 1e6, else scientific."""
    if fmt.endswith("s") and fmt[:-1].isdigit():
        return _sig(x, int(fmt[:-1]))
    return f"{x:{fmt}}"


def _sig(x, n):
    """x with n significant digits (fixed notation for 1e-3 <= |x| < 1e6, else scientific)."""
    if x == 0 or not np.isfinite(x):
        return f"{x:g}"
    e = int(np.floor(np.log10(abs(x))))
    if -3 <= e < 6:
        return f"{x:.{max(n - 1 - e, 0)}f}"
    return f"{x:.{n - 1}e}"


def _f(x, fmt):
    """A number, or a {"mean", "std"} pair written mean±std (the std with the mean's decimals)."""
    if x is None:
        return "-"
    if isinstance(x, dict) and "mean" in x:
        m = _fmt1(x["mean"], fmt)
        if "e" in m or "." not in m:
            return f"{m}±{_fmt1(x['std'], fmt)}"
        return f"{m}±{x['std']:.{len(m.split('.')[1])}f}"
    return _fmt1(x, fmt)


class Table:
    def __init__(self, title, header):
        self.title, self.header, self.rows = title, header, []

    def add(self, *cells):
        self.rows.append([str(c) for c in cells])

    def text(self):
        w = [max(len(str(h)), *(len(r[i]) for r in self.rows)) for i, h in enumerate(self.header)]
        line = "  ".join("-" * x for x in w)
        out = [self.title, line, "  ".join(f"{h:<{w[0]}}" if i == 0 else f"{h:>{w[i]}}" for i, h in enumerate(self.header)), line]
        for r in self.rows:
            out.append("  ".join(f"{c:<{w[0]}}" if i == 0 else f"{c:>{w[i]}}" for i, c in enumerate(r)))
        out.append(line)
        return "\n".join(out)

    def markdown(self):
        def cells(r):
            return "| " + " | ".join(c.replace("|", "\\|") for c in r) + " |"  # a | in a cell is escaped
        out = [f"**{self.title}**", "", cells(self.header),
               "|" + "|".join(["---"] + ["---:"] * (len(self.header) - 1)) + "|"]
        out += [cells(r) for r in self.rows]
        return "\n".join(out)


def tables(res):
    d = res["designs"]
    T = []
    t = Table("Actuator forces (RMS per wheel and overall = root of the mean of the 4 mean squares) [N]",
              ["design", "source", "F1", "F2", "F3", "F4", "overall", "corr F1-F2", "corr F3-F4"])
    for key, _, lab in RUNS[1:]:
        for src, name in (("time_domain", "10 s fmpy"), ("analytic", "analytic")):
            m = d[key][src]
            t.add(lab, name, *(f"{x:.0f}" for x in m["rms_force_per_wheel_N"]), f"{m['rms_force_N']:.0f}",
                  _f(m["corr_F1_F2"], "+.3f"), _f(m["corr_F3_F4"], "+.3f"))
        s = d[key]["seeds"]
        if s:
            t.add(lab, f"{len(s['seeds'])} seeds x 10 s", *(_f(x, ".0f") for x in s["rms_force_per_wheel_N"]),
                  _f(s["rms_force_N"], ".0f"), _f(s["corr_F1_F2"], "+.3f"), _f(s["corr_F3_F4"], "+.3f"))
        lr = res["long_run"]["designs"][key]
        t.add(lab, f"long {res['long_run']['duration_s']:g} s", *(f"{x:.0f}" for x in lr["rms_force_per_wheel_N"]),
              f"{lr['rms_force_N']:.0f}", _f(lr["corr_F1_F2"], "+.3f"), "")
    T.append(t)

    for src, name in (("time_domain", "10 s fmpy co-simulation"), ("analytic", "analytic stationary (discrete 1 ms loop)")):
        t = Table(f"ISO 2631-1 Wk-weighted RMS vertical acceleration [m/s²] and ratio to Vehicle CoG (Fig. 15), {name}",
                  ["design", "F rms [N]"] + SIGNALS)
        for key, _, lab in RUNS:
            m = d[key][src]
            t.add(lab, f"{m['rms_force_N']:.0f}", *(_sig(m['weighted_rms'][s], 4) for s in SIGNALS))
        for key, _, lab in RUNS:
            m = d[key][src]
            t.add(f"  ratio {lab}", "", *(f"{m['ratio_to_cog'][s]:.3f}" for s in SIGNALS))
        T.append(t)

    T.append(ordering_table(res))
    T.append(occupants_table(res))
    T.append(subjects_either_seat_table(res))

    dur = res["config"]["duration_s"]
    for what, fmt, get in (("head-1 Wk-weighted RMS [m/s²]", WRMS, lambda m: m["weighted_rms"]["head1"]),
                           ("head-2 Wk-weighted RMS [m/s²]", WRMS, lambda m: m["weighted_rms"]["head2"]),
                           ("RMS force [N]", ".0f", lambda m: m["rms_force_N"]),
                           ("RMS stroke zs1 [mm]", "3s", lambda m: 1e3 * m["stroke_rms_m"]["zs1"])):
        t = Table(f"Statistics of the {what}: one {dur:g} s record, seeds, long run, stationary values",
                  ["design", f"{dur:g} s fmpy", f"seeds {dur:g} s mean±std", f"expected, paper road", "expected 1σ",
                   "long run", "analytic"])
        for key, _, lab in RUNS:
            m, a, s, lr = d[key]["time_domain"], d[key]["analytic"], d[key]["seeds"], res["long_run"]["designs"][key]
            if key == "passive" and what.startswith("RMS force"):
                continue
            sc = d[key]["expected_scatter_10s_rel"]
            sig = sc["weighted_rms"]["head1" if "head-1" in what else "head2"] if "Wk" in what else \
                sc["rms_force_N"] if "force" in what else sc["stroke_zs1"]
            sm = None
            if s:
                g = s["weighted_rms"]["head1"] if "head-1" in what else s["weighted_rms"]["head2"] if "head-2" in what \
                    else s["rms_force_N"] if "force" in what else s["stroke_rms_m"]["zs1"]
                sm = g if "stroke" not in what else {"mean": 1e3 * g["mean"], "std": 1e3 * g["std"]}
            t.add(lab, _f(get(m), fmt), _f(sm, fmt), _f(get(d[key]['paper_road_expectation']), fmt),
                  "-" if sig is None else f"{100 * sig:.1f} %", _f(get(lr), fmt), _f(get(a), fmt))
        T.append(t)

    t = Table("Long run vs analytic: relative error [%] (long run = mean square over 4 track-sign patterns)",
              ["design", "F rms"] + SIGNALS + ["max |err|"])
    for key, _, lab in RUNS:
        e = res["long_run"]["designs"][key]["rel_error_vs_analytic"]
        vals = [e["rms_force_N"]] + [e["weighted_rms"][s] for s in SIGNALS]
        t.add(lab, *(_f(None if v is None else 100 * v, "+.2f") for v in vals),
              f"{100 * max(abs(v) for v in vals if v is not None):.2f}")
    T.append(t)

    t = Table("PSD band means 4-7 Hz (Fig. 14): head 1 [(m/s²)²/Hz], forces [N²/Hz]",
              ["design", "head1 10 s", "head1 analytic", "head2 10 s", "head2 analytic", "F1 10 s", "F2 10 s", "F3 10 s", "F4 10 s"])
    for key, _, lab in RUNS:
        m, a = d[key]["time_domain"], d[key]["analytic"]
        t.add(lab, f"{m['psd_head1_4_7Hz']:{PSD}}", f"{a['psd_head1_4_7Hz']:{PSD}}", f"{m['psd_head2_4_7Hz']:{PSD}}",
              f"{a['psd_head2_4_7Hz']:{PSD}}", *(_sig(x, 3) for x in m["psd_force_4_7Hz_per_wheel"]))
    T.append(t)

    t = Table("Suspension strokes and tire deformations, RMS [mm] (10 s fmpy / analytic)",
              ["design"] + [f"zs{i}" for i in range(1, 5)] + [f"zt{i}" for i in range(1, 5)])
    for key, _, lab in RUNS:
        m, a = d[key]["time_domain"], d[key]["analytic"]
        t.add(lab, *(f"{1e3 * m['stroke_rms_m'][f'zs{i}']:.2f}/{1e3 * a['stroke_rms_m'][f'zs{i}']:.2f}" for i in range(1, 5)),
              *(f"{1e3 * m['tire_deformation_rms_m'][f'zt{i}']:.2f}/{1e3 * a['tire_deformation_rms_m'][f'zt{i}']:.2f}" for i in range(1, 5)))
    T.append(t)

    t = Table("Robustness (Passenger design, passenger 1 replaced, §4.5.2, Figs 17-18)",
              ["passenger 1", "kp3 [N/m]", "cp3 [N s/m]", "head1 wRMS 10 s", "head1 wRMS analytic", "vs nominal",
               "PSD 4-7 Hz 10 s", "PSD 4-7 Hz analytic", "F rms 10 s [N]"])
    rb = res["robustness"]
    for s in SUBJECTS:
        r = rb[s]
        t.add(s, f"{r['kp3']:.0f}", f"{r['cp3']:.0f}", _sig(r['head1_weighted_rms'], 4), _sig(r['head1_weighted_rms_analytic'], 4),
              f"{100 * (r['head1_weighted_rms_analytic'] / rb['nominal']['head1_weighted_rms_analytic'] - 1):+.1f} %",
              f"{r['psd_head1_4_7Hz']:{PSD}}", f"{r['psd_head1_4_7Hz_analytic']:{PSD}}", f"{r['rms_force_N']:.0f}")
    T.append(t)

    T.append(bias_table(res))
    return T


def ordering_table(res):
    """The comparison (Fig. 15's columns) under each master ordering: the design records'
    analytic values at that loop delay beside the paper-length fmpy run of that ordering."""
    mo, dur = res["master_orderings"], res["config"]["duration_s"]
    t = Table("The comparison under each master ordering: ISO 2631-1 Wk-weighted RMS [m/s²] and RMS force, "
              "analytic (design records' loop_delays) and the "
              f"{dur:g} s fmpy run of that master on the same road",
              ["master", "loop delay", "design", "ρ", "F rms [N]"] + SIGNALS +
              ["head1 / CoG", f"head1 {dur:g} s fmpy", f"F rms {dur:g} s fmpy [N]"])
    for o in mo["orderings"]:
        for key, _, lab in DESIGNS:
            m = o["designs"][key]
            t.add(o["label"], str(o["loop_delay"]), lab, f"{m['spectral_radius']:.5f}", f"{m['rms_force_N']:.0f}",
                  *(_sig(m["weighted_rms"][s], 4) for s in SIGNALS), f"{m['ratio_to_cog']['head1']:.3f}",
                  _sig(m["time_domain"]["weighted_rms_head1"], 4), f"{m['time_domain']['rms_force_N']:.0f}")
    a, td = res["designs"]["passive"]["analytic"], res["designs"]["passive"]["time_domain"]
    t.add("any (no controller)", "-", "Passive", "-", "0", *(_sig(a["weighted_rms"][s], 4) for s in SIGNALS),
          f"{a['ratio_to_cog']['head1']:.3f}", _sig(td["weighted_rms"]["head1"], 4), "0")
    return t


def bias_table(res):
    """Steady response to a constant bias on every sensor, from the records' DC gains."""
    b = res["bias_response"]
    t = Table(f"Sensor bias: DC gain of the implemented controllers (max |K(1)| over the 4x4 matrix) and the "
              f"steady force for a {b['bias_m_s2']:g} m/s² bias on every sensor (= bias x row sums of K(1))",
              ["design", "max |K(1)| [N per m/s²]", "F1 [N]", "F2 [N]", "F3 [N]", "F4 [N]", "max |F| [N]"])
    for key, _, lab in DESIGNS:
        m = b["designs"][key]
        t.add(lab, _sig(m["dc_gain_max_abs_N_per_m_s2"], 3), *(_sig(x, 3) for x in m["steady_force_N"]),
              _sig(m["steady_force_max_abs_N"], 3))
    return t


# ---------------------------------------------------------------------------------------------
# claims

def claim_a_per_ordering(res):
    """Claim (a) decided under each master ordering with the rule of the main verdict: the
    Passenger design has the lowest analytic head-1 Wk RMS of the paper's three designs at that
    loop delay, and the designs' analytic RMS forces are within EQUAL_FORCE_TOL of each other."""
    out = []
    for o in res["master_orderings"]["orderings"]:
        v = {k: o["designs"][k]["weighted_rms"]["head1"] for k, _, _ in PAPER}
        vt = {k: o["designs"][k]["time_domain"]["weighted_rms_head1"] for k, _, _ in PAPER}
        f = [o["designs"][k]["rms_force_N"] for k, _, _ in PAPER]
        spread = max(f) / min(f) - 1.0
        ok, eq = min(v, key=v.get) == "passenger", spread <= EQUAL_FORCE_TOL
        out.append({"ordering": o["id"], "label": o["label"], "loop_delay": o["loop_delay"],
                    "verdict": "confirmed" if ok and eq else "holds, but not at equal force" if ok else "not confirmed",
                    "holds_ordering": ok, "equal_force": eq, "force_spread": spread,
                    "lowest": min(v, key=v.get), "lowest_time_domain": min(vt, key=vt.get),
                    "head1_weighted_rms": v, "head1_weighted_rms_time_domain": vt})
    return out

def _forces(d, src):
    return {k: d[k][src]["rms_force_N"] for k, _, _ in PAPER}


def _force_text(d, src):
    f = _forces(d, src)
    return ", ".join(f"{LABEL[k]} {f[k]:.0f} N" for k in f)


def _equal_force(d, src):
    f = list(_forces(d, src).values())
    spread = max(f) / min(f) - 1.0
    return spread <= EQUAL_FORCE_TOL, spread


def claims(res):
    d = res["designs"]
    out = []
    eq, spread = _equal_force(d, "analytic")
    force_note = (f"RMS forces (analytic): {_force_text(d, 'analytic')}; 10 s run: {_force_text(d, 'time_domain')}. "
                  + ("The designs are at equal force (within ±5 %)." if eq else
                     f"The forces differ by {100 * spread:.0f} % (max/min): this is NOT a comparison at equal force "
                     "(the paper's is at 1000 N), so a lower acceleration may simply be bought with more force."))

    def lowest(metric_fn, src):
        v = {k: metric_fn(d[k][src]) for k, _, _ in PAPER}
        return min(v, key=v.get) == "passenger", v

    def fmt(v, f=WRMS):
        return ", ".join(f"{LABEL[k]} {_fmt1(v[k], f)}" for k in v)

    # (a)
    ok_a, va = lowest(lambda m: m["weighted_rms"]["head1"], "analytic")
    ok_t, vt = lowest(lambda m: m["weighted_rms"]["head1"], "time_domain")
    verdict = ("confirmed" if ok_a and eq else "holds, but not at equal force" if ok_a else "not confirmed")
    per = claim_a_per_ordering(res)
    per_text = "Under each master ordering (analytic values of the design records at its loop delay): " + \
        "; ".join(f"{p['label']}, loop delay {p['loop_delay']}: {p['verdict']} ({fmt(p['head1_weighted_rms'])}; "
                  f"RMS forces spread {100 * p['force_spread']:.1f} %; lowest in the 10 s run of that master: "
                  f"{LABEL[p['lowest_time_domain']]})" for p in per) + ". "
    out.append({"id": "a", "claim": "The Passenger design gives the lowest head-1 weighted RMS at equal force",
                "verdict": verdict, "holds_ordering": ok_a, "equal_force": eq, "per_ordering": per,
                "text": f"head-1 Wk-weighted RMS [m/s²], analytic: {fmt(va)}; 10 s run: {fmt(vt)} "
                        f"(lowest in the 10 s run: {'Passenger' if ok_t else LABEL[min(vt, key=vt.get)]}). "
                        f"Passive car: {_sig(d['passive']['analytic']['weighted_rms']['head1'], 4)} (analytic). "
                        + per_text + force_note})
    # (b)
    ok_a, va = lowest(lambda m: m["psd_head1_4_7Hz"], "analytic")
    ok_t, vt = lowest(lambda m: m["psd_head1_4_7Hz"], "time_domain")
    verdict = ("confirmed" if ok_a and eq else "holds, but not at equal force" if ok_a else "not confirmed")
    out.append({"id": "b", "claim": "The Passenger design gives the lowest head-1 PSD in 4-7 Hz",
                "verdict": verdict, "holds_ordering": ok_a, "equal_force": eq,
                "text": f"head-1 PSD band mean 4-7 Hz [(m/s²)²/Hz], analytic: {fmt(va, PSD)}; 10 s run (Welch): {fmt(vt, PSD)}. "
                        f"Force PSD 4-7 Hz F1 [N²/Hz], 10 s: " +
                        ", ".join(f"{LABEL[k]} {_sig(d[k]['time_domain']['psd_force_4_7Hz_per_wheel'][0], 3)}" for k, _, _ in PAPER)
                        + ". " + force_note})
    # (c)
    ra = d["passenger"]["analytic"]["ratio_to_cog"]["head2"]
    rt = d["passenger"]["time_domain"]["ratio_to_cog"]["head2"]
    ok = ra <= 1.0
    out.append({"id": "c", "claim": "Head 2 is not increased by the Passenger design relative to the Vehicle CoG design",
                "verdict": ("confirmed" if ok and eq else "holds, but not at equal force" if ok else
                            "not confirmed" if ra > 1.02 else "not confirmed (within 2 %)"),
                "holds_ordering": ok, "equal_force": eq,
                "text": f"head-2 weighted RMS ratio Passenger / Vehicle CoG: analytic {ra:.3f} ({100 * (ra - 1):+.1f} %), "
                        f"10 s run {rt:.3f}; Seat Position / Vehicle CoG: analytic {d['seat']['analytic']['ratio_to_cog']['head2']:.3f}. "
                        f"Passive / Vehicle CoG: {d['passive']['analytic']['ratio_to_cog']['head2']:.3f}. " + force_note})
    # (d)
    c = {k: d[k]["analytic"]["corr_F1_F2"] for k, _, _ in PAPER}
    ct = {k: d[k]["time_domain"]["corr_F1_F2"] for k, _, _ in PAPER}
    c34 = {k: d[k]["analytic"]["corr_F3_F4"] for k, _, _ in PAPER}
    ok_cog = c["cog"] > 0.0
    ok_other = c["seat"] < 0.0 and c["passenger"] < 0.0
    ratio21 = {k: d[k]["analytic"]["rms_force_per_wheel_N"][1] / d[k]["analytic"]["rms_force_per_wheel_N"][0] for k, _, _ in PAPER}
    out.append({"id": "d", "claim": "Vehicle CoG forces in phase left-right; Seat Position and Passenger left-right opposite",
                "verdict": "confirmed" if ok_cog and ok_other else ("partly: CoG in phase, the others not opposite" if ok_cog else "not confirmed"),
                "holds_ordering": ok_cog and ok_other, "equal_force": eq,
                "text": f"corr(F1, F2) analytic: {fmt(c, '+.3f')}; 10 s run: {fmt(ct, '+.3f')}; corr(F3, F4) analytic: {fmt(c34, '+.3f')}. "
                        f"RMS F2/F1 (right/left front): {fmt(ratio21, '.2f')}."})
    # (e)
    rb = res["robustness"]
    h = {s: rb[s]["head1_weighted_rms_analytic"] for s in SUBJECTS}
    ht = {s: rb[s]["head1_weighted_rms"] for s in SUBJECTS}
    s1_high = max(h, key=h.get) == "subject1"
    s2_below, s3_below = h["subject2"] < h["nominal"], h["subject3"] < h["nominal"]
    parts = [("subject 1 highest", s1_high), ("subject 2 below nominal", s2_below), ("subject 3 below nominal", s3_below)]
    n_ok = sum(p[1] for p in parts)
    out.append({"id": "e", "claim": "Robustness: subject 1 highest head-1 RMS, subjects 2 and 3 below nominal",
                "verdict": "confirmed" if n_ok == 3 else ("not confirmed" if n_ok == 0 else "partly: " + "; ".join(
                    f"{n} {'yes' if ok else 'no'}" for n, ok in parts)),
                "holds_ordering": n_ok == 3, "parts": {n: ok for n, ok in parts},
                "text": "head-1 weighted RMS [m/s²] (Passenger design), analytic: " +
                        ", ".join(f"{s} {_sig(h[s], 4)}" for s in SUBJECTS) + "; 10 s run: " +
                        ", ".join(f"{s} {_sig(ht[s], 4)}" for s in SUBJECTS) + ". Paper: above 7 Hz subject 1's head PSD "
                        "exceeds the nominal one; ours, PSD band mean 7-12 Hz (analytic) [(m/s²)²/Hz]: " +
                        ", ".join(f"{s} {rb[s]['psd_head1_7_12Hz_analytic']:{PSD}}" for s in SUBJECTS) +
                        (" (subject 1 above nominal: yes). " if rb["subject1"]["psd_head1_7_12Hz_analytic"] >
                         rb["nominal"]["psd_head1_7_12Hz_analytic"] else " (subject 1 above nominal: no). ") +
                        _force_spread(rb)})
    return out


def _force_spread(rb):
    f = [rb[s]["rms_force_N_analytic"] for s in SUBJECTS]
    spread = max(f) / min(f) - 1.0
    txt = f"RMS force with the four passengers 1: {min(f):.0f}-{max(f):.0f} N (spread {spread:.1e})"
    if spread < 1e-6:
        txt += ("; the forces do not depend on passenger 1's k_p3/c_p3 at all: as in the paper, the passengers do not "
                "load the vehicle (one-way coupling, vehicle-model/MODEL.md), so the subjects change only the "
                "seat-to-head path under the same seat motion")
    return txt + "."


def statistics_text(res):
    d = res["designs"]
    lines = []
    for key in ("cog", "passenger"):
        sc = d[key]["expected_scatter_10s_rel"]
        s = d[key]["seeds"]
        obs = "" if not s else (f", observed over {len(s['seeds'])} seeds: head 1 "
                                f"{100 * s['weighted_rms']['head1']['std'] / s['weighted_rms']['head1']['mean']:.1f} %, force "
                                f"{100 * s['rms_force_N']['std'] / s['rms_force_N']['mean']:.1f} %")
        lines.append(f"{d[key]['label']}: expected 1-sigma scatter of a {sc['record_s']:g} s record: head-1 weighted RMS "
                     f"{100 * sc['weighted_rms']['head1']:.1f} % (a Gaussian road of the same PSD: "
                     f"{100 * sc['weighted_rms_gaussian_road']['head1']:.1f} %), RMS force {100 * sc['rms_force_N']:.1f} %{obs}.")
    errs = [abs(v) for k in d for v in [res["long_run"]["designs"][k]["rel_error_vs_analytic"]["rms_force_N"],
                                        *res["long_run"]["designs"][k]["rel_error_vs_analytic"]["weighted_rms"].values()]
            if v is not None]
    lines.append(f"Long run ({res['long_run']['duration_s']:g} s, four track-sign patterns): largest deviation from the "
                 f"analytic values {100 * max(errs):.2f} % over the RMS forces and the 7 weighted RMS values.")
    return " ".join(lines)


WHY = {
    "a": "Our weights W1-W4 are our own (Fig. 7 is missing). At equal force the Seat Position design can beat the "
         "Passenger design on head 1 when W1 (a band-pass on the unweighted head acceleration) matches the ISO Wk "
         "weighting less well than the seat signal does: the seat-to-head path of the passenger model is passive, "
         "so controlling the seat controls the head too; with our weights this happens for a narrow W1 (ζ = 0.5: "
         "Seat 0.137 vs Passenger 0.186), not for one as wide as Wk (ζ = 1, the default; suspension-designs/"
         "README.md). If the designs are not at equal force (see above), the ordering also mixes in the effect of force.",
    "b": "As (a); the 4-7 Hz band mean also depends on the W1 peak (6.4 Hz, ζ 1.0, ours) against the head resonance of our "
         "passenger model.",
    "c": "A design that uses mostly the left actuators for passenger 1 leaves passenger 2's seat to the passive "
         "suspension (the right seat barely responds to left forces, see (d)), while the Vehicle CoG design reduces "
         "the heave that both seats share.",
    "d": "The front seats sit at p_y = ±0.4 m ≈ I_r/(M_b·T_f/2) = 0.41 m, so a force at the opposite front wheel "
         "produces almost no vertical acceleration at a seat (the seat is near the centre of percussion of a roll+heave "
         "input at the other side). A design for passenger 1 therefore acts mostly with the left wheels (small F2, see "
         "RMS F2/F1); the little F2 it commands can follow the heave content it shares with F1 (in phase), "
         "so with our geometry left-right opposite forces buy little at the seat.",
    "e": "The robustness ordering depends on where each subject's seat-to-head resonance sits relative to W1 and to "
         "the body modes of our model; subjects 2 and 3 (softer / more damped) shift or flatten the 4-7 Hz peak.",
}


def _kw1_text(res):
    dr = res.get("design_records", {})
    def kw1(x):
        return "?" if x is None else f"{x:.0f}"
    return ", ".join(f"{LABEL[k]} K_w1 = {kw1(dr[k]['discrete'].get('kw1'))}, "
                     f"γ = {_sig(dr[k]['discrete'].get('gamma', float('nan')), 5)}"
                     for k, _, _ in DESIGNS if k in dr)


def occupants_text(res):
    """The answer of the Occupants section: how far both front heads come down together at
    1000 N, against the Passenger design (head 1) and the Vehicle CoG design (head 2)."""
    o = res.get("occupants")
    if not o:
        return ""
    d = o["designs"]
    occ, pas, cog, pv = d["occupants"], d["passenger"], d["cog"], res["designs"]["passive"]["analytic"]["weighted_rms"]
    txt = (f"At {occ['rms_force_N']:.0f} N RMS force the Occupants design (both front heads in z1, equal weights) "
           f"brings head 1 to {occ['head1']:.4f} and head 2 to {occ['head2']:.4f} m/s² (Wk-weighted RMS, analytic; "
           f"passive car {pv['head1']:.4f} / {pv['head2']:.4f}). The Passenger design reaches {pas['head1']:.4f} on "
           f"head 1 ({occ['head1'] / pas['head1']:.2f}x less than the Occupants design's head 1) but leaves head 2 at "
           f"{pas['head2']:.4f}; the Vehicle CoG design gives head 2 {cog['head2']:.4f} "
           f"({cog['head2'] / occ['head2']:.2f}x the Occupants design's). Both heads together: the larger of the two is "
           f"{max(occ['head1'], occ['head2']):.4f} for Occupants, {max(pas['head1'], pas['head2']):.4f} for Passenger, "
           f"{max(cog['head1'], cog['head2']):.4f} for Vehicle CoG.")
    t = o.get("tradeoff")
    if t:
        best = min(t, key=lambda p: max(p["head1"], p["head2"]))
        txt += (f" Trade-off (Fig. 19, {len(t)} head weightings (cos θ, sin θ), each tuned to "
                f"{sum(p['rms_force_N'] for p in t) / len(t):.0f} N): head 1 from {min(p['head1'] for p in t):.4f} "
                f"(θ = 0, head 2 {t[0]['head2']:.4f}) to {max(p['head1'] for p in t):.4f} (θ = 90°); the smallest "
                f"larger-of-the-two is {max(best['head1'], best['head2']):.4f} at θ = {best['angle_deg']:.1f}°. "
                "The points are H∞ designs, not RMS optima: the curve is not monotonic (a weighting between "
                "the ends can be beaten on both heads by another), which says how loosely an H∞ weight steers "
                "a weighted RMS.")
    return txt


def subjects_either_seat_table(res):
    """Every design with each Table 4 subject in seat 1 (head 1) and in seat 2 (head 2): the
    design records' analytic values of the discrete 1 ms loop."""
    t = Table("Robustness to the passengers, every design: head-1 Wk-weighted RMS [m/s²] with the subject in "
              "seat 1, head-2 with the subject in seat 2 (the other passenger nominal; analytic, design records)",
              ["design"] + [f"head1, {s} in seat 1" for s in SUBJECTS] + [f"head2, {s} in seat 2" for s in SUBJECTS])
    dr = res.get("design_records", {})
    for key, _, lab in DESIGNS:
        r = dr.get(key, {}).get("discrete", {})
        h1, h2 = r.get("robustness_head1_weighted_rms"), r.get("robustness_head2_weighted_rms")
        if h1 and h2:
            t.add(lab, *(_sig(x, 4) for x in h1), *(_sig(x, 4) for x in h2))
    return t


def occupants_table(res):
    o = res.get("occupants") or {}
    t = Table("Every occupant: head 1 and head 2 Wk-weighted RMS [m/s²] at the designs' RMS force (analytic) and "
              "the Occupants design's trade-off points", ["design / θ", "weights (head 1, head 2)", "F rms [N]",
                                                         "head1", "head2", "larger"])
    for key, _, lab in DESIGNS:
        m = o.get("designs", {}).get(key)
        if m:
            t.add(lab, "-", f"{m['rms_force_N']:.0f}", _sig(m["head1"], 4), _sig(m["head2"], 4),
                  _sig(max(m["head1"], m["head2"]), 4))
    for p in o.get("tradeoff") or []:
        t.add(f"Occupants θ = {p['angle_deg']:.1f}°", f"{p['head1_weight']:.3f}, {p['head2_weight']:.3f}",
              f"{p['rms_force_N']:.0f}", _sig(p["head1"], 4), _sig(p["head2"], 4), _sig(max(p["head1"], p["head2"]), 4))
    return t


def claims_text(cl):
    lines = ["Claims of the paper (section 4.5) checked against this reproduction", "=" * 66]
    for c in cl:
        lines.append(f"({c['id']}) {c['claim']}: {c['verdict'].upper()}")
        lines.append(f"    {c['text']}")
        if c["verdict"] != "confirmed":
            lines.append(f"    Why it may differ: {WHY[c['id']]}")
    return "\n".join(lines)


def index_md(res, cl, tabs, figs):
    from .plots import FILES
    cfg = res["config"]
    md = ["# Reproduction of Suzuki & Takahashi, section 4 (H∞ active suspension for the passenger)", "",
          f"Generated by `suspension-reproduce` (`python -m suspension_tools.reproduce`). Paper-length run: {cfg['duration_s']:g} s, 1 ms, "
          f"{cfg['master']}, {cfg['road']}, seed {cfg['seed']}; {cfg['passengers']}. Metrics after a {cfg['discard_s']:g} s start-up. "
          f"Analytic values: stationary statistics of the discrete 1 ms loop (design records; the passive car "
          f"from impulse responses of the same loop). Long run: {res['long_run']['duration_s']:g} s per configuration "
          f"({res['long_run'].get('engine', 'binary')}). {cfg['weighting']}.", "",
          f"Designs: {_kw1_text(res)}; the paper compares at 1000 N RMS force: every comparison below lists the "
          "actual RMS forces.", "", "## Claims", ""]
    for c in cl:
        md.append(f"- **({c['id']}) {c['claim']}: {c['verdict']}.** {c['text']}")
        if c["verdict"] != "confirmed":
            md.append(f"  *Why it may differ:* {WHY[c['id']]}")
    md += ["", "## Every occupant", "", occupants_text(res), ""]
    md += ["", "## Statistics", "", statistics_text(res), "", "## Tables", ""]
    for t in tabs:
        md += [t.markdown(), ""]
    md += ["## Figures", ""]
    names = {11: "time histories", 12: "actuating forces", 13: "Lissajous figures", 14: "PSDs",
             15: "RMS ratios", 16: "seat-to-head transmissibility of the subjects", 17: "head 1 PSD per subject",
             18: "head 1 RMS per subject", 19: "head 1 against head 2: the Occupants trade-off"}
    for n, f in FILES.items():
        md += [f"### Fig. {n}: {names[n]}", "", f"![Fig. {n}]({f})", ""]
    return "\n".join(md)


def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items() if not str(k).startswith("_")}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, float) and not np.isfinite(o):
        return None
    return o


def write(out_dir, res, series, quiet=False):
    from . import plots
    out_dir.mkdir(parents=True, exist_ok=True)
    tabs = tables(res)
    cl = claims(res)
    res["claims"] = cl
    (out_dir / "results.json").write_text(json.dumps(_clean(res), indent=1))
    figs = plots.make_all(out_dir, res, series)
    (out_dir / "index.md").write_text(index_md(res, cl, tabs, figs))
    if not quiet:
        for t in tabs:
            print()
            print(t.text())
        print()
        print(claims_text(cl))
        print()
        print("Statistics: " + statistics_text(res))
        print()
        print(f"wrote {out_dir / 'results.json'}, {out_dir / 'index.md'} and {len(figs)} figures")
    return tabs, cl
