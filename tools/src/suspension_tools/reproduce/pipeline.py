"""The reproduction pipeline: runs, metrics, analytic values, long runs, robustness."""
from __future__ import annotations

import time

import numpy as np

from . import analytic
from .metrics import add_ratios, mean_std, record_metrics
from .sim import (DESIGNS, RUNS, SIGNALS, SUBJECTS, Paths, ReproduceError, simulate,
                  fmpy_run, matched_road, paper_road)

#: The master orderings of the per-ordering comparison: (id, label, loop delay in samples of
#: the design records' ``loop_delays``, run_loop order and latency of the fmpy run). A sequential
#: master (plant first or controller first: the same loop, tests/python/test_masters.py) applies
#: the force computed from a measurement at once; a Jacobi master one sample later (the design
#: model); a rig's transport delay adds its samples to that.
ORDERINGS = [("sequential", "sequential (plant first or controller first)", 0, "plant-first", 0),
             ("jacobi", "Jacobi", 1, "jacobi", 0),
             ("jacobi+latency", "Jacobi + 1 sample of latency", 2, "jacobi", 1)]

#: Constant sensor bias of the bias-response table [m/s²] (on every measurement).
BIAS = 0.1

#: Sylvester-Hadamard sign patterns of the four tracks: for every pair of tracks i != j the
#: products s_i s_j sum to zero over the four patterns, so the mean of the four records' mean
#: squares has no track-cross terms (the only random part of a record's mean square with our
#: exact-amplitude road generator): a variance-reduced long-run estimate (antithetic variates).
SIGNS = np.array([[1, 1, 1, 1], [1, -1, 1, -1], [1, 1, -1, -1], [1, -1, -1, 1]], dtype=float)


class Log:
    def __init__(self, quiet=False):
        self.quiet, self.t0 = quiet, time.time()

    def __call__(self, msg):
        if not self.quiet:
            print(f"[{time.time() - self.t0:6.1f} s] {msg}", flush=True)


def _record_analytic(rec, freq):
    """The 'analytic' block of a design: the design record's stationary (Lyapunov) values of
    the discrete 1 ms loop; the head-1 4-7 Hz PSD band mean from the record if present, else
    from the frequency-domain analysis (impulse responses) of the same loop."""
    st = rec["stats"]
    psd = st.get("psd_head1_4_7hz")
    return {
        "source": "design record (discrete 1 ms loop, Lyapunov)",
        "rms_force_N": float(st["rms_force_n"]),
        "rms_force_per_wheel_N": [float(x) for x in st["rms_force_per_wheel_n"]],
        "weighted_rms": dict(zip(SIGNALS, map(float, st["weighted_rms"]))),
        "rms": dict(zip(SIGNALS, map(float, st["rms"]))),
        "psd_head1_4_7Hz": float(psd) if psd is not None else freq["psd_head1_4_7Hz"],
        "psd_head1_4_7Hz_source": "design record" if psd is not None else "frequency domain (impulse responses)",
        "psd_head2_4_7Hz": freq["psd_head2_4_7Hz"],
        "corr_F1_F2": float(st["corr_f1_f2"]),
        "corr_F3_F4": freq["corr_F3_F4"],
        "stroke_rms_m": freq["stroke_rms_m"],
        "tire_deformation_rms_m": freq["tire_deformation_rms_m"],
    }


def _freq_block(fr, source):
    keys = ["rms_force_N", "rms_force_per_wheel_N", "weighted_rms", "rms", "psd_head1_4_7Hz",
            "psd_head2_4_7Hz", "corr_F1_F2", "corr_F3_F4", "stroke_rms_m", "tire_deformation_rms_m"]
    out = {k: fr[k] for k in keys}
    out["source"] = source
    return out


def _rel(a, b):
    return None if a is None or b is None or b == 0 else a / b - 1.0


def run(out_dir=None, duration=10.0, seed=1, long_duration=300.0, seeds=8, discard=1.0,
        impulse_seconds=20.0, paths=None, quiet=False, parallel=2, engine="binary"):
    """Everything but the files. ``engine``: what runs the impulse responses, seeds and long
    records (the monolithic 'binary' or 'fmpy'; the paper-length runs are always fmpy)."""
    log = Log(quiet)
    paths = paths or Paths()
    paths.check(need_binary=engine == "binary")
    if duration <= discard + 0.5:
        raise ReproduceError(f"--duration {duration} s must exceed the discarded start ({discard} s) by 0.5 s")
    recs = {k: paths.design_file(k) for k, _, _ in DESIGNS}
    drec = {k: recs[k]["discrete"]["record"] for k in recs}
    road_m = analytic.road_model(drec["passenger"])
    series = {}

    # 1. the paper-length co-simulation through fmpy
    road = paper_road(duration, seed)
    td, td_series = {}, {}
    for key, name, label in RUNS:
        log(f"fmpy co-simulation {label:14s} {duration:g} s, Jacobi, 1 ms, ISO 8608 C at 16.6 m/s, seed {seed}")
        r = fmpy_run(paths, road, key)
        if not np.all(np.isfinite(r.y)):
            raise ReproduceError(f"the {label} loop diverged in the fmpy co-simulation")
        td[key] = record_metrics(r, discard, with_series=True)
        td_series[key] = r
    add_ratios(td)

    # 2. the same road under the other master orderings (fmpy), the three designs
    td_orders = {}
    for oid, olabel, delay, order, latency in ORDERINGS:
        if oid == "jacobi":
            td_orders[oid] = {k: td[k] for k, _, _ in DESIGNS}
            continue
        td_orders[oid] = {}
        for key, _, label in DESIGNS:
            log(f"fmpy co-simulation {label:14s} {duration:g} s, {olabel} (loop delay {delay})")
            r = fmpy_run(paths, road, key, order=order, latency=latency)
            if not np.all(np.isfinite(r.y)):
                raise ReproduceError(f"the {label} loop diverged in the fmpy co-simulation, {olabel}")
            td_orders[oid][key] = record_metrics(r, discard)

    # 3. robustness (time domain): passenger 1 replaced by the subjects, Passenger design
    rob_td = {"nominal": td["passenger"]}
    rob_series = {"nominal": td_series["passenger"]}
    for s, (kp3, cp3) in SUBJECTS.items():
        if s == "nominal":
            continue
        log(f"fmpy co-simulation Passenger design, passenger 1 = {s} (kp3 {kp3:g}, cp3 {cp3:g})")
        r = fmpy_run(paths, road, "passenger", kp3, cp3)
        rob_td[s] = record_metrics(r, discard, with_series=True)
        rob_series[s] = r

    # frequency-domain analysis of the same discrete loop (impulse responses, monolithic loop)
    log(f"impulse responses of the discrete loop ({impulse_seconds:g} s per wheel) for "
        f"{len(RUNS) + len(SUBJECTS) - 1} configurations ({engine})")
    configs = {k: (k, None, None) for k, _, _ in RUNS}
    configs.update({f"passenger/{s}": ("passenger", *SUBJECTS[s]) for s in SUBJECTS if s != "nominal"})
    road_p = analytic.paper_road_model(drec["passenger"])
    freq = analytic.analyse(paths, configs, road_m, n_imp=int(round(impulse_seconds / 1e-3)),
                            parallel=parallel, engine=engine, paper_road=road_p)
    worst_tail = max(v["impulse_tail_energy"] for v in freq.values())
    if worst_tail > 1e-6:
        log(f"WARNING: impulse responses not decayed (tail energy {worst_tail:.1e}); raise --impulse-seconds")

    # 4a. several seeds of paper-length records (monolithic loop)
    seed_stats = {}
    if seeds > 1:
        log(f"{seeds} seeds x {duration:g} s for {len(RUNS)} configurations ({engine})")
        jobs = [(paper_road(duration, seed + i), k, None, None) for i in range(seeds) for k, _, _ in RUNS]
        rs = simulate(paths, jobs, engine, parallel)
        per_seed = []
        for i in range(seeds):
            m = {key: record_metrics(rs[i * len(RUNS) + j], discard) for j, (key, _, _) in enumerate(RUNS)}
            add_ratios(m)
            per_seed.append(m)
        for key, _, _ in RUNS:
            seed_stats[key] = mean_std([m[key] for m in per_seed])
            seed_stats[key]["seeds"] = list(range(seed, seed + seeds))

    # 4b. long run on the road model of the analytic values, four track-sign patterns
    part = long_duration / 4.0
    log(f"long run: {long_duration:g} s per configuration = 4 track-sign patterns x {part:g} s "
        f"({engine}, road with the design's {road_m['cutoff_cycles_per_m']} cycle/m cut-off)")
    zl = matched_road(part, seed + 1000, road_m["cutoff_cycles_per_m"], road_m["gd_n0"], road_m["speed"])
    jobs = [(zl * s, k, None, None) for k, _, _ in RUNS for s in SIGNS]
    rs = simulate(paths, jobs, engine, parallel)
    long_run = {"duration_s": long_duration, "engine": engine, "parts": 4, "part_duration_s": part, "discard_s": min(5.0, part / 4),
                "seed": seed + 1000,
                "road": f"ISO 8608 G_d(n0) = {road_m['gd_n0']:g} m^3 at {road_m['speed']} m/s, first-order "
                        f"cut-off {road_m['cutoff_cycles_per_m']} cycle/m (the analytic model), four independent "
                        "tracks, each part with the tracks' signs of one row of a 4x4 Hadamard matrix",
                "designs": {}}
    for j, (key, _, _) in enumerate(RUNS):
        parts = rs[4 * j:4 * j + 4]
        long_run["designs"][key] = _long_stats(parts, long_run["discard_s"], freq[key], drec.get(key), part)

    # assemble
    designs = {}
    for key, _, label in RUNS:
        fr = freq[key]
        if key == "passive":
            an = _freq_block(fr, "frequency domain: impulse responses of the discrete 1 ms loop (F = 0) "
                                 "with the analytic road model and the analogue Wk weighting")
            an["corr_F1_F2"] = an["corr_F3_F4"] = None
        else:
            an = _record_analytic(drec[key], fr)
        tdm = {k: v for k, v in td[key].items() if not k.startswith("_")}
        designs[key] = {"label": label, "time_domain": tdm, "analytic": an,
                        "frequency_domain_check": _freq_block(fr, "frequency domain: impulse responses of the "
                                                                  "discrete 1 ms loop"),
                        "paper_road_expectation": _freq_block(fr["paper_road"], "frequency domain on the paper's "
                                                              "road (ISO line, hard cut at 0.011 cycle/m): the "
                                                              "expected values of the paper-length runs"),
                        "seeds": seed_stats.get(key),
                        "expected_scatter_10s_rel": _scatter(fr, duration - discard)}
    add_ratios({k: v["analytic"] for k, v in designs.items()})
    add_ratios({k: v["frequency_domain_check"] for k, v in designs.items()})
    add_ratios({k: v["paper_road_expectation"] for k, v in designs.items()})
    add_ratios({k: v["time_domain"] for k, v in designs.items()})

    robustness = {}
    for s, (kp3, cp3) in SUBJECTS.items():
        fr = freq["passenger" if s == "nominal" else f"passenger/{s}"]
        robustness[s] = {"kp3": kp3, "cp3": cp3,
                         "head1_weighted_rms": rob_td[s]["weighted_rms"]["head1"],
                         "head1_weighted_rms_analytic": fr["weighted_rms"]["head1"],
                         "psd_head1_4_7Hz": rob_td[s]["psd_head1_4_7Hz"],
                         "psd_head1_4_7Hz_analytic": fr["psd_head1_4_7Hz"],
                         "psd_head1_7_12Hz_analytic": _band(fr, 7.0, 12.0),
                         "rms_force_N": rob_td[s]["rms_force_N"],
                         "rms_force_N_analytic": fr["rms_force_N"]}

    results = {
        "config": {"duration_s": duration, "seed": seed, "dt_s": 1e-3, "master": "fmpy, Jacobi",
                   "road": "ISO 8608 class C, 16.6 m/s, 4 independent tracks (suspension_tools.ridecomfort)",
                   "passengers": "seats 1 (front left) and 2 (front right)", "discard_s": discard,
                   "long_duration_s": long_duration, "seeds": seeds, "engine": engine, "analytic_road_model": road_m,
                   "paper_road_model": road_p,
                   "weighting": "ISO 2631-1 Wk (digital, Rimell & Mansfield) in the time domain; analogue in the analytic values",
                   "psd": "Welch (Hann, 50 %), band mean over 4 <= f < 7 Hz"},
        "designs": designs,
        "long_run": long_run,
        "robustness": robustness,
        "master_orderings": _master_orderings(drec, td_orders, duration),
        "bias_response": _bias_response(drec),
        "occupants": _occupants(drec, paths.tradeoff_file()),
        "design_records": {k: {"continuous": recs[k]["continuous"]["record"], "discrete": drec[k]} for k in recs},
    }
    series.update(td=td_series, td_metrics=td, rob=rob_series, rob_metrics=rob_td, freq=freq)
    log("done")
    return results, series


def _band(fr, lo, hi):
    f = fr["psd"]["f"]
    sel = (f >= lo) & (f < hi)
    return float(np.mean(fr["psd"]["head1"][sel]))


def _scatter(fr, T):
    sc = fr["scatter_1s"]
    return {"rms_force_N": float(sc["rms_force_N"][0] / np.sqrt(T)),
            "weighted_rms": {s: float(sc["weighted_rms"][s][0] / np.sqrt(T)) for s in SIGNALS},
            "weighted_rms_gaussian_road": {s: float(sc["weighted_rms"][s][1] / np.sqrt(T)) for s in SIGNALS},
            "stroke_zs1": float(sc["stroke_zs1"][0] / np.sqrt(T)),
            "record_s": T}


def _long_stats(parts, discard, fr, drec, part):
    ms = [record_metrics(p, discard) for p in parts]
    # variance-reduced: mean of the four mean squares
    f_ms = np.mean([np.array(m["rms_force_per_wheel_N"]) ** 2 for m in ms], axis=0)
    w = {s: float(np.sqrt(np.mean([m["weighted_rms"][s] ** 2 for m in ms]))) for s in SIGNALS}
    out = {"rms_force_N": float(np.sqrt(np.mean(f_ms))), "rms_force_per_wheel_N": [float(x) for x in np.sqrt(f_ms)],
           "weighted_rms": w,
           "psd_head1_4_7Hz": float(np.mean([m["psd_head1_4_7Hz"] for m in ms])),
           "stroke_rms_m": {k: float(np.sqrt(np.mean([m["stroke_rms_m"][k] ** 2 for m in ms]))) for k in ms[0]["stroke_rms_m"]},
           "tire_deformation_rms_m": {k: float(np.sqrt(np.mean([m["tire_deformation_rms_m"][k] ** 2 for m in ms])))
                                      for k in ms[0]["tire_deformation_rms_m"]},
           "corr_F1_F2": None if ms[0]["corr_F1_F2"] is None else float(np.mean([m["corr_F1_F2"] for m in ms])),
           "single_parts": {"rms_force_N": [m["rms_force_N"] for m in ms],
                            "weighted_rms": {s: [m["weighted_rms"][s] for m in ms] for s in SIGNALS}},
           "expected_scatter_single_part_rel": _scatter(fr, part - discard)}
    ref = None
    if drec is not None:
        st = drec["stats"]
        ref = {"rms_force_N": st["rms_force_n"], "weighted_rms": dict(zip(SIGNALS, st["weighted_rms"]))}
        out["analytic_source"] = "design record"
    else:
        ref = {"rms_force_N": fr["rms_force_N"], "weighted_rms": fr["weighted_rms"]}
        out["analytic_source"] = "frequency domain (impulse responses)"
    out["rel_error_vs_analytic"] = {"rms_force_N": _rel(out["rms_force_N"], ref["rms_force_N"]),
                                    "weighted_rms": {s: _rel(w[s], ref["weighted_rms"][s]) for s in SIGNALS}}
    return out


def _master_orderings(drec, td_orders, duration):
    """The comparison under each master ordering (ORDERINGS): the design records' stationary
    (Lyapunov) values of the discrete 1 ms loop at that loop delay (``loop_delays``: spectral
    radius, RMS force, the 7 Wk-weighted RMS) with their ratios to the Vehicle CoG design, and
    head-1 Wk RMS and RMS force of the paper-length fmpy run of that ordering (same road)."""
    orderings = []
    for oid, label, delay, order, latency in ORDERINGS:
        designs = {}
        for key, _, _ in DESIGNS:
            at = {d["delay"]: d for d in drec[key].get("loop_delays") or []}.get(delay)
            if at is None:
                raise ReproduceError(f"the {key} design record has no loop delay {delay} "
                                     "(an old dist/designs? rebuild with bash scripts/build.sh)")
            m = td_orders[oid][key]
            designs[key] = {"spectral_radius": float(at["spectral_radius"]), "rms_force_N": float(at["rms_force_n"]),
                            "weighted_rms": dict(zip(SIGNALS, map(float, at["weighted_rms"]))),
                            "time_domain": {"duration_s": duration, "rms_force_N": m["rms_force_N"],
                                            "weighted_rms_head1": m["weighted_rms"]["head1"]}}
        add_ratios(designs)
        orderings.append({"id": oid, "label": label, "loop_delay": delay,
                          "fmpy": {"order": order, "latency_samples": latency}, "designs": designs})
    return {"source": "analytic: design records (discrete.record.loop_delays, the stationary values of the "
                      "discrete 1 ms loop at 0, 1, 2 samples of loop delay); time_domain: fmpy run_loop of that "
                      "order on the paper-length road",
            "orderings": orderings}


def _bias_response(drec, bias=BIAS):
    """Steady forces for a constant bias on every measurement: the design records' DC gain of
    the implemented controller, K(1) = D + C (I - A)^-1 B from each measurement (column) to each
    force (row) [N per m/s²] (``dc_gain_n_per_m_s2``). In the stable loop's steady state the
    car's accelerations are 0, so the controller reads the bias alone and commands K(1) b 1
    (b times the row sums)."""
    out = {"bias_m_s2": bias, "source": "design records (discrete.record.dc_gain_n_per_m_s2)", "designs": {}}
    for key, _, _ in DESIGNS:
        g = np.array(drec[key]["dc_gain_n_per_m_s2"], dtype=float)
        f = bias * g.sum(axis=1)
        out["designs"][key] = {"dc_gain_N_per_m_s2": g.tolist(), "dc_gain_max_abs_N_per_m_s2": float(np.abs(g).max()),
                               "steady_force_N": [float(x) for x in f],
                               "steady_force_max_abs_N": float(np.abs(f).max())}
    return out


def _occupants(drec, tradeoff):
    """Every occupant at 1000 N: the analytic head-1 and head-2 Wk RMS of each design (design
    records, discrete 1 ms loop) and the Occupants design's trade-off curve between the two
    heads (suspension-designs --tradeoff: head weights (cos θ, sin θ), each point tuned to the
    target force), if the build wrote it."""
    heads = {}
    for key, _, _ in DESIGNS:
        st = drec[key]["stats"]
        w = dict(zip(SIGNALS, map(float, st["weighted_rms"])))
        heads[key] = {"head1": w["head1"], "head2": w["head2"], "rms_force_N": float(st["rms_force_n"])}
    out = {"source": "design records (discrete 1 ms loop, Lyapunov); trade-off: dist/designs/occupants_tradeoff.json",
           "designs": heads, "tradeoff": None}
    if tradeoff is not None:
        out["tradeoff"] = [{"angle_deg": p["angle_deg"], "head1_weight": p["head1_weight"],
                            "head2_weight": p["head2_weight"], "kw1": p["kw1"], "rms_force_N": p["rms_force_n"],
                            "head1": p["head1_weighted_rms"], "head2": p["head2_weighted_rms"],
                            "spectral_radius": p["spectral_radius"]} for p in tradeoff["points"]]
    return out
