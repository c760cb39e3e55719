"""The reproduction pipeline (suspension_tools.reproduce, ``suspension-reproduce``): structure of
its outputs on a short road, the long-run statistics against the analytic stationary values of
the design records (3 %), the per-master-ordering comparison and the bias response against the
records' loop_delays and DC gains, and properties our designs have (robust to re-tuning K_w1).

One pipeline run (module fixture) serves every test: paper-length runs shortened to 2.5 s, the
impulse responses and a 300 s long run per configuration through fmpy (no JSON round trip: the
fastest engine here; the closed-loop binary runs the same loop, see test_closed_loop.py).

Length of the long run: with our road generator (random phases, exact amplitudes) the only random
part of a record's mean square are the cross terms between the four independent tracks; the
pipeline computes their expected scatter from the impulse responses (``expected_scatter_*``):
about 1.3-1.5 % (weighted RMS) and 3-4 % (RMS force) for a single 75 s record, 4 % / 11 % for a
10 s record. The long run therefore averages the mean squares over the four Hadamard sign
patterns of the tracks, which cancels those cross terms exactly (antithetic variates); what is
left is window leakage and the digital-vs-analogue Wk (< 0.7 %): measured < 1 % at 300 s.
"""
import json
import pathlib
import subprocess
import sys

import pytest

from suspension_tools.reproduce import pipeline, report
from suspension_tools.reproduce.plots import FILES
from suspension_tools.reproduce.sim import SIGNALS, SUBJECTS, Paths

KEYS = ["passive", "cog", "seat", "passenger", "occupants"]
DESIGN_KEYS = ["cog", "seat", "passenger", "occupants"]
PAPER_KEYS = ["cog", "seat", "passenger"]  # the designs the paper's claims compare


@pytest.fixture(scope="module")
def out(plant_fmu, controller_fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    res, series = pipeline.run(duration=2.5, seed=3, long_duration=300.0, seeds=0, discard=0.5,
                               impulse_seconds=20.0, paths=Paths(dist=plant_fmu.parent), quiet=True,
                               engine="fmpy")
    report.write(d, res, series, quiet=True)
    return d, json.loads((d / "results.json").read_text())


def test_results_structure_and_plots(out):
    d, r = out
    for k in KEYS:
        for src in ("time_domain", "analytic"):
            m = r["designs"][k][src]
            assert isinstance(m["rms_force_N"], float) and len(m["rms_force_per_wheel_N"]) == 4
            assert set(m["weighted_rms"]) == set(SIGNALS) and set(m["ratio_to_cog"]) == set(SIGNALS)
            assert m["psd_head1_4_7Hz"] > 0
            assert "corr_F1_F2" in m
        assert r["designs"][k]["time_domain"]["weighted_rms"]["head1"] > 0
    assert r["designs"]["passive"]["time_domain"]["rms_force_N"] == 0.0
    assert r["designs"]["passive"]["time_domain"]["corr_F1_F2"] is None
    assert all(r["designs"]["cog"][s]["ratio_to_cog"]["head1"] == pytest.approx(1.0) for s in ("time_domain", "analytic"))
    assert set(r["long_run"]["designs"]) == set(KEYS)
    assert set(r["robustness"]) == set(SUBJECTS)
    assert all(r["robustness"][s]["head1_weighted_rms"] > 0 for s in SUBJECTS)
    assert set(r["design_records"]) == set(DESIGN_KEYS)
    assert [c["id"] for c in r["claims"]] == list("abcde")
    md = (d / "index.md").read_text()
    for f in FILES.values():
        p = d / f
        assert p.exists() and p.stat().st_size > 5000 and p.read_bytes()[:4] == b"\x89PNG", f
        assert f"]({f})" in md


@pytest.mark.parametrize("key", DESIGN_KEYS)
def test_long_run_matches_analytic_within_3_percent(out, key):
    _, r = out
    lr = r["long_run"]["designs"][key]
    assert lr["analytic_source"] == "design record"
    errs = {"rms_force_N": lr["rel_error_vs_analytic"]["rms_force_N"]}
    errs.update(lr["rel_error_vs_analytic"]["weighted_rms"])
    bad = {k: f"{100 * v:+.2f} %" for k, v in errs.items() if abs(v) > 0.03}
    assert not bad, bad


def test_frequency_domain_analysis_reproduces_the_design_records(out):
    """Impulse responses of the simulated loop + road PSD == the records' Lyapunov values."""
    _, r = out
    for k in DESIGN_KEYS:
        fd, an = r["designs"][k]["frequency_domain_check"], r["designs"][k]["analytic"]
        assert fd["rms_force_N"] == pytest.approx(an["rms_force_N"], rel=0.005)
        for s in SIGNALS:
            assert fd["weighted_rms"][s] == pytest.approx(an["weighted_rms"][s], rel=0.005), (k, s)
        assert fd["corr_F1_F2"] == pytest.approx(an["corr_F1_F2"], abs=0.01)


def test_scatter_estimate_is_consistent_with_the_long_run_parts(out):
    """The four parts of the long run scatter about as the cross-term formula predicts."""
    _, r = out
    import numpy as np
    for k in DESIGN_KEYS:
        lr = r["long_run"]["designs"][k]
        parts = np.array(lr["single_parts"]["weighted_rms"]["head1"])
        sigma = lr["expected_scatter_single_part_rel"]["weighted_rms"]["head1"]
        assert 0.002 < sigma < 0.05
        assert np.max(np.abs(parts / r["designs"][k]["analytic"]["weighted_rms"]["head1"] - 1)) < 5 * sigma


def test_passenger_design_lowers_head1_below_the_cog_design(out):
    _, r = out
    a = {k: r["designs"][k]["analytic"]["weighted_rms"]["head1"] for k in KEYS}
    assert a["passenger"] < 0.97 * a["cog"]
    assert a["passenger"] < 0.97 * a["passive"]
    p = {k: r["designs"][k]["analytic"]["psd_head1_4_7Hz"] for k in KEYS}
    assert p["passenger"] < 0.9 * p["cog"]


def test_cog_design_forces_in_phase_and_symmetric(out):
    _, r = out
    an = r["designs"]["cog"]["analytic"]
    assert an["corr_F1_F2"] > 0.9 and an["corr_F3_F4"] > 0.9
    f = an["rms_force_per_wheel_N"]
    assert f[0] == pytest.approx(f[1], rel=0.05) and f[2] == pytest.approx(f[3], rel=0.05)
    assert r["designs"]["cog"]["time_domain"]["corr_F1_F2"] > 0.9


def test_passenger_design_uses_mostly_the_left_actuators(out):
    """Passenger 1 sits front left (seat at p_y = 0.4 m ~ I_r/(M_b T_f/2), vehicle-model/MODEL.md)."""
    _, r = out
    f = r["designs"]["passenger"]["analytic"]["rms_force_per_wheel_N"]
    assert f[0] > 2 * f[1] and f[2] > 2 * f[3]


def test_master_orderings_are_the_records_loop_delays(out, plant_fmu):
    """The per-ordering comparison (results.json master_orderings, its index.md table, claim (a)
    under each ordering) holds the design records' loop_delays: sequential = delay 0, Jacobi =
    delay 1 (= the records' stats, the main comparison), Jacobi + 1 sample of latency = delay 2;
    the Jacobi row's fmpy values are the paper-length run of the main comparison."""
    d, r = out
    mo = r["master_orderings"]["orderings"]
    assert [(o["id"], o["loop_delay"], o["fmpy"]["order"], o["fmpy"]["latency_samples"]) for o in mo] == \
        [("sequential", 0, "plant-first", 0), ("jacobi", 1, "jacobi", 0), ("jacobi+latency", 2, "jacobi", 1)]
    md = (d / "index.md").read_text()
    assert "**The comparison under each master ordering" in md
    for o in mo:
        for k in DESIGN_KEYS:
            rec = json.loads((plant_fmu.parent / "designs" / f"{k}.json").read_text())["discrete"]["record"]
            at = {x["delay"]: x for x in rec["loop_delays"]}[o["loop_delay"]]
            m = o["designs"][k]
            assert (m["spectral_radius"], m["rms_force_N"]) == (at["spectral_radius"], at["rms_force_n"])
            assert [m["weighted_rms"][s] for s in SIGNALS] == at["weighted_rms"]
            assert m["ratio_to_cog"]["head1"] == pytest.approx(
                m["weighted_rms"]["head1"] / o["designs"]["cog"]["weighted_rms"]["head1"])
            assert 0 < m["time_domain"]["weighted_rms_head1"] < 2.0 and m["time_domain"]["rms_force_N"] > 100
            if o["id"] == "jacobi":
                main = r["designs"][k]
                assert m["rms_force_N"] == main["analytic"]["rms_force_N"]
                assert m["weighted_rms"] == main["analytic"]["weighted_rms"]
                assert m["time_domain"]["weighted_rms_head1"] == main["time_domain"]["weighted_rms"]["head1"]
            label = {"cog": "Vehicle CoG", "seat": "Seat Position", "passenger": "Passenger", "occupants": "Occupants"}[k]
            assert f"| {o['label']} | {o['loop_delay']} | {label} | {m['spectral_radius']:.5f} |" in md
    per = r["claims"][0]["per_ordering"]
    assert [p["ordering"] for p in per] == [o["id"] for o in mo]
    for p, o in zip(per, mo):
        h = {k: o["designs"][k]["weighted_rms"]["head1"] for k in PAPER_KEYS}
        assert p["lowest"] == min(h, key=h.get)
        assert p["holds_ordering"] == (p["lowest"] == "passenger")
        f = [o["designs"][k]["rms_force_N"] for k in PAPER_KEYS]
        assert p["force_spread"] == pytest.approx(max(f) / min(f) - 1)
    # our designs: the Passenger design lowest on head 1 at every delay (the records' margin is 20-25 %)
    assert all(p["holds_ordering"] for p in per)


def test_bias_response_is_the_records_dc_gain(out, plant_fmu):
    """Steady force for a 0.1 m/s² bias on every sensor = 0.1 x the row sums of the records'
    DC gain matrix; the washout in front of every design makes it vanish (the README: < 1e-6 N;
    measured < 1e-10 N)."""
    d, r = out
    b = r["bias_response"]
    assert b["bias_m_s2"] == 0.1
    md = (d / "index.md").read_text()
    assert "**Sensor bias: DC gain of the implemented controllers" in md
    assert "| design | max \\|K(1)\\| [N per m/s²] | F1 [N] |" in md, "a | in a cell is escaped"
    for k in DESIGN_KEYS:
        g = json.loads((plant_fmu.parent / "designs" / f"{k}.json").read_text())["discrete"]["record"]["dc_gain_n_per_m_s2"]
        m = b["designs"][k]
        assert m["dc_gain_N_per_m_s2"] == g
        assert m["dc_gain_max_abs_N_per_m_s2"] == max(abs(x) for row in g for x in row)
        assert m["steady_force_N"] == pytest.approx([0.1 * sum(row) for row in g], rel=1e-12, abs=0)
        assert m["steady_force_max_abs_N"] == max(abs(x) for x in m["steady_force_N"])
        assert m["steady_force_max_abs_N"] < 1e-6


@pytest.mark.parametrize("command", [
    [str(pathlib.Path(sys.executable).parent / "suspension-reproduce")],
    [sys.executable, "-m", "suspension_tools.reproduce"]], ids=["console-script", "python-m"])
def test_cli_help_and_missing_fmus_message(tmp_path, command):
    """The installed command and its ``python -m`` form, without PYTHONPATH and from another
    directory."""
    env = {"PATH": "/usr/bin:/bin"}
    h = subprocess.run(command + ["--help"], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert h.returncode == 0 and "--long-duration" in h.stdout and "--out" in h.stdout, h.stderr
    e = subprocess.run(command + ["--dist", str(tmp_path / "nothing"), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert e.returncode == 2
    assert "bash scripts/build.sh" in e.stderr and "Traceback" not in e.stderr


def test_every_occupant_section_and_tradeoff(out):
    """The Occupants design in the report: its heads against the Passenger (head 1) and
    Vehicle CoG (head 2) designs, and the trade-off curve of suspension-designs --tradeoff:
    12 head weightings from head 1 only (θ = 0) to head 2 only (90°), each at 1000 N, mirror
    images of each other on the symmetric car, the ends leaving the unweighted head near the
    passive car's value."""
    d_out, r = out
    o = r["occupants"]
    d = o["designs"]
    assert max(d["occupants"]["head1"], d["occupants"]["head2"]) < 0.5 * d["passenger"]["head2"]
    assert max(d["occupants"]["head1"], d["occupants"]["head2"]) < 0.5 * d["cog"]["head2"]
    t = o["tradeoff"]
    assert len(t) == 12 and t[0]["angle_deg"] == 0.0 and t[-1]["angle_deg"] == 90.0
    assert all(abs(p["rms_force_N"] / 1000.0 - 1) < 0.01 and p["spectral_radius"] < 1.0 for p in t)
    for p, q in zip(t, t[::-1]):
        assert p["head1"] == pytest.approx(q["head2"], rel=1e-3)
    passive = r["designs"]["passive"]["analytic"]["weighted_rms"]
    assert t[0]["head2"] == pytest.approx(passive["head2"], rel=0.02)
    assert t[0]["head1"] < 0.2 * passive["head1"]
    md = (d_out / "index.md").read_text()
    assert "## Every occupant" in md and "fig19_occupants_tradeoff.png" in md
    assert (d_out / "fig19_occupants_tradeoff.png").stat().st_size > 10_000


def test_subjects_in_either_seat_table(out, plant_fmu):
    """Every design's records carry head 1 with each subject in seat 1 and head 2 with each in
    seat 2; the report's table shows them; the Occupants design keeps both heads low for every
    subject (below half the passive car's nominal value)."""
    d, r = out
    md = (d / "index.md").read_text()
    assert "**Robustness to the passengers, every design" in md
    passive = r["designs"]["passive"]["analytic"]["weighted_rms"]
    for k in DESIGN_KEYS:
        rec = r["design_records"][k]["discrete"]
        assert len(rec["robustness_head1_weighted_rms"]) == 4 and len(rec["robustness_head2_weighted_rms"]) == 4
    occ = r["design_records"]["occupants"]["discrete"]
    assert max(occ["robustness_head1_weighted_rms"]) < 0.5 * passive["head1"]
    assert max(occ["robustness_head2_weighted_rms"]) < 0.5 * passive["head2"]
    # the nominal entries are the records' own head values
    assert occ["robustness_head2_weighted_rms"][0] == pytest.approx(occ["stats"]["weighted_rms"][6], rel=1e-9)
