"""Tests of suspension_tools.ridecomfort (ISO 8608 road profiles, ISO 2631-1 weightings), and
the package as an independent oracle of the Rust crate ``ride``: the analogue Wk/Wd responses
and transfer functions, the class PSDs, the generated roads' periodograms and the reproduction's
cut-off road against the crate's numbers (``ride-table``, ride/src/bin/ride-table.rs).

Reference values: ISO 2631-1:1997 Table 3 (principal frequency weightings, factors x 1000),
one-third-octave bands 0.5-80 Hz.  The standard itself is not freely available; the values are
taken from public transcriptions of Table 3 found with the code-search tool (an
``ISO2631Analyzer`` Python class: "Exact frequency weightings from ISO 2631-1 Tables 3 and 4";
an ``overall_aw_value`` Python function; a C# ride-comfort class with 1/3-octave limits
0.45-90 Hz).  All three agree digit for digit, including Wd(10 Hz) = 212, which is a misprint of
the published table: the Wd curve is proportional to 1/f above 4 Hz (8 Hz: 0.253 x 8 = 2.02;
12.5 Hz: 0.161 x 12.5 = 2.01; but 0.212 x 10 = 2.12), and the Annex A formula gives 0.2017.
The filter parameters (f1..Q6) were checked against ISO 8041's parameter table as reproduced in
the Larson Davis HVM200 Reference Manual, Table 3.1.
"""
import json
import subprocess

import numpy as np
import pytest
from suspension_tools.reproduce.sim import matched_road
from suspension_tools.ridecomfort import iso2631, iso8608

BANDS = np.array([0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0,
                  12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0])
TABLE3 = {
    "Wk": np.array([418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988,
                    902, 768, 636, 513, 405, 314, 246, 186, 132]) / 1000.0,
    "Wd": np.array([853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253, 212,
                    161, 125, 100, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1]) / 1000.0,
}
# the misprinted entry of the published table (see module doc): excluded from the 2 % check
MISPRINT = {"Wd": [list(BANDS).index(10.0)], "Wk": []}
TOL = 0.02


def _check(weighting, mag):
    ref = TABLE3[weighting]
    rel = mag / ref - 1.0
    ok = np.ones(BANDS.size, bool)
    ok[MISPRINT[weighting]] = False
    assert np.max(np.abs(rel[ok])) < TOL, dict(zip(BANDS[ok], np.round(rel[ok], 4)))
    return np.max(np.abs(rel[ok]))


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_analogue_weighting_matches_iso_table3(weighting):
    err = _check(weighting, iso2631.freq_weight(BANDS, weighting))
    assert err < 0.005  # the table is rounded to 3 digits: the formulas reproduce it to < 0.5 %


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_digital_weighting_1khz_matches_iso_table3(weighting):
    _check(weighting, iso2631.digital_freq_weight(BANDS, weighting, 1000.0))
    dig = iso2631.digital_freq_weight(BANDS, weighting, 1000.0)
    ana = iso2631.freq_weight(BANDS, weighting)
    assert np.max(np.abs(dig / ana - 1.0)) < 0.01


def test_wd_10hz_table_entry_is_the_misprint():
    assert iso2631.freq_weight(10.0, "Wd") == pytest.approx(0.2017, abs=5e-4)


def test_transfer_function_equals_sections():
    f = np.logspace(-1, 2.5, 50)
    for w in ("Wk", "Wd"):
        num, den = iso2631.transfer_function(w)
        s = 2j * np.pi * f
        h = np.polyval(num, s) / np.polyval(den, s)
        np.testing.assert_allclose(np.abs(h), iso2631.freq_weight(f, w), rtol=1e-9)
    assert len(iso2631.transfer_function("Wk")[1]) == 9  # 8th order
    assert len(iso2631.transfer_function("Wd")[1]) == 7  # 6th order


def test_weighted_rms_of_sines():
    fs = 1000.0
    t = np.arange(0, 20.0, 1 / fs)
    for f0, w in ((4.0, "Wk"), (1.0, "Wd"), (16.0, "Wk")):
        x = np.sin(2 * np.pi * f0 * t)
        aw = iso2631.weighted_rms(x, fs, w, discard=5.0)
        assert aw == pytest.approx(iso2631.digital_freq_weight(f0, w, fs) / np.sqrt(2), rel=2e-3)
        assert aw == pytest.approx(iso2631.freq_weight(f0, w) / np.sqrt(2), rel=1e-2)
    assert iso2631.rms(np.ones(10) * 3.0) == pytest.approx(3.0)


def test_welch_and_band_mean_white_noise():
    rng = np.random.default_rng(1)
    fs = 100.0
    x = rng.standard_normal(2 ** 16)
    f, p = iso2631.welch_psd(x, fs)
    # one-sided PSD of unit-variance white noise sampled at fs: 2/fs
    assert iso2631.band_mean(f, p, 5.0, 45.0) == pytest.approx(2.0 / fs, rel=0.03)
    with pytest.raises(ValueError):
        iso2631.band_mean(f, p, 60.0, 70.0)


def test_class_values():
    assert [iso8608.gd_n0(c) for c in "ABCDEFGH"] == pytest.approx(
        [16e-6, 64e-6, 256e-6, 1024e-6, 4096e-6, 16384e-6, 65536e-6, 262144e-6])
    assert iso8608.psd_class("C", 1.0) == pytest.approx(256e-6 * 0.01)
    # temporal: G(f) = G_d(f/v)/v
    assert iso8608.temporal_psd("C", 16.6, 16.6) == pytest.approx(256e-6 * 0.01 / 16.6)
    with pytest.raises(ValueError):
        iso8608.gd_n0("Z")


def test_profile_psd_is_exact_on_grid_and_deterministic():
    t, z = iso8608.road_profile("C", 16.6, 10.0, 1e-3, seed=3)
    assert z.shape == (10001, 4) and t[-1] == pytest.approx(10.0)
    _, z2 = iso8608.road_profile("C", 16.6, 10.0, 1e-3, seed=3)
    np.testing.assert_array_equal(z, z2)
    # tracks independent (different phases)
    assert abs(np.corrcoef(z.T)[0, 1]) < 0.9
    # periodogram of the whole (periodic) record equals G_d exactly at the grid frequencies
    n = z.shape[0]
    dx = 16.6e-3
    nk = np.arange(n // 2 + 1) / (n * dx)
    per = 2.0 * np.abs(np.fft.rfft(z[:, 0])) ** 2 * dx / n
    band = (nk >= 0.011) & (nk < 0.5 / dx) & (nk > 0)
    np.testing.assert_allclose(per[band], iso8608.psd_class("C", nk[band]), rtol=1e-9)
    assert np.all(per[~band][1:-1] < 1e-20)


def test_rear_delay():
    v, dt, wb = 16.6, 1e-3, 2.8
    t, z = iso8608.road_profile("C", v, 10.0, dt, seed=5, rear_delay_wheelbase=True,
                                 n_max=2.0)  # band-limited so that linear interpolation is exact to 0.2 %
    d = wb / v
    k = int(np.ceil(d / dt))
    # rear(t) = front(t - d): compare with linear interpolation of the front record
    zi = np.interp(t[k:] - d, t, z[:, 0])
    assert np.max(np.abs(z[k:, 2] - zi)) < 0.02 * np.std(z[:, 0])
    zi = np.interp(t[k:] - d, t, z[:, 1])
    assert np.max(np.abs(z[k:, 3] - zi)) < 0.02 * np.std(z[:, 1])


def test_profile_welch_psd_within_10_percent_of_class_line():
    """Welch PSD of a long spatial profile vs the class C line, 0.05-5 cycle/m.

    Record: 2**22 samples at dx = 0.05 m (210 km), Welch with nperseg 8192 (dn = 2.44e-3
    cycle/m, about 1000 half-overlapping Hann segments), then averaged in one-third-octave bands
    from 0.05 cycle/m to 5 cycle/m (20 bands; the lowest holds 5 bins).  For Gaussian data the
    relative standard deviation of one Welch bin would be about 1/sqrt(0.9 K) ~ 3 % and of a band
    mean <= 2.5 %; the window bias for the n^-2 slope is < 0.3 % at 0.05 cycle/m.  So +/-10 % is
    at least 4 standard deviations even in the lowest band.  The random-phase profile has
    deterministic amplitudes, which makes the estimate even steadier: over seeds 0..9 the largest
    band deviation was 1.1 % (seed 0: 0.7 %).  The test uses seed 0.
    """
    dx = 0.05
    n = 2 ** 22
    _, z = iso8608.road_profile("C", 1.0, (n - 1) * dx, dx, seed=0, tracks=1)
    f, p = iso2631.welch_psd(z[:, 0], 1.0 / dx, nperseg=8192)
    edges = 0.05 * 2.0 ** (np.arange(0, 21) / 3.0)
    edges = np.append(edges[edges < 4.9], 5.0)  # last band 4.0-5.0 cycle/m
    ratios = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (f >= lo) & (f < hi)
        ratios.append(np.mean(p[sel]) / np.mean(iso8608.psd_class("C", f[sel])))
    ratios = np.array(ratios)
    assert len(ratios) == 20
    assert np.max(np.abs(ratios - 1.0)) < 0.10, np.round(ratios, 3)


# ---------------------------------------------------------------------------------------------
# The Python package against the ride crate (two implementations of the same formulas: numpy's
# polynomial algebra and complex evaluation here, the crate's own in Rust). Both must agree to
# rounding: a relative 1e-12 (measured: a few 1e-16).

RIDE_SPEED, RIDE_N_CUT = 16.6, 0.01  # the paper's speed, the designs' road cut-off [cycle/m]
RIDE_F = np.concatenate([BANDS, np.logspace(-2, 3, 41)])
RIDE_N = np.logspace(-3, 1, 25)
RIDE_RTOL = 1e-12


def _ride_table(exe, f, n):
    r = subprocess.run([str(exe), "--f", ",".join(map(repr, map(float, f))),
                        "--n", ",".join(map(repr, map(float, n))), "--speed", repr(RIDE_SPEED),
                        "--n-cut", repr(RIDE_N_CUT)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def crate(ride_table):
    return _ride_table(ride_table, RIDE_F, RIDE_N)


def _close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (what, a.shape, b.shape)
    rel = np.abs(a - b) / np.maximum(np.abs(b), 1e-300)
    assert np.max(rel) < RIDE_RTOL, (what, float(np.max(rel)))


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_weighting_matches_the_ride_crate(crate, weighting):
    c = crate["weightings"][weighting]
    h = iso2631.freq_response(RIDE_F, weighting)
    _close(iso2631.freq_weight(RIDE_F, weighting), c["magnitude"], "magnitude")
    ref = np.array(c["re"]) + 1j * np.array(c["im"])
    assert np.max(np.abs(h - ref) / np.abs(ref)) < RIDE_RTOL, "complex response"
    num, den = iso2631.transfer_function(weighting)
    _close(num[num != 0], np.array(c["num"])[np.array(c["num"]) != 0], "numerator")
    assert len(num) == len(c["num"]) and np.array_equal(num == 0, np.array(c["num"]) == 0)
    _close(den, c["den"], "denominator")


def test_road_class_psds_match_the_ride_crate(crate):
    for cls in iso8608.CLASSES:
        c = crate["roads"][cls]
        _close(iso8608.gd_n0(cls), c["gd_n0"], f"{cls} G_d(n0)")
        _close(iso8608.psd_class(cls, RIDE_N), c["displacement_psd"], f"{cls} G_d(n)")
        _close(iso8608.temporal_psd(cls, RIDE_F, RIDE_SPEED), c["temporal_psd"], f"{cls} G(f)")


def _periodogram(z, dt):
    """One-sided periodogram [unit^2/Hz] of each column of a record sampled every dt: the
    generators' roads are periodic in the record length, so it is their PSD on the grid."""
    n = z.shape[0]
    return np.fft.rfftfreq(n, d=dt), 2.0 * np.abs(np.fft.rfft(z, axis=0)) ** 2 * dt / n


def test_generated_roads_have_the_ride_crates_psd(ride_table):
    """The paper's road (road_profile, class C, 16.6 m/s, 4 tracks) has the crate's temporal
    class PSD G(f) at every grid frequency of its band, and the reproduction's long-run road
    (matched_road, the design records' road model) the crate's first-order shaping-filter PSD
    at every grid frequency above 0: the roads the products simulate are the ones the designs'
    analytic values assume."""
    dt, duration = 1e-3, 20.0
    _, z = iso8608.road_profile("C", RIDE_SPEED, duration, dt, seed=4)
    f, per = _periodogram(z, dt)
    n_spatial = f / RIDE_SPEED
    band = np.flatnonzero((n_spatial >= 0.011) & (f > 0))  # road_profile's default band
    pick = band[np.unique(np.geomspace(1, band.size, 40).astype(int)) - 1]
    table = _ride_table(ride_table, f[pick], [0.1])["roads"]["C"]
    for k in range(4):
        np.testing.assert_allclose(per[pick, k], table["temporal_psd"], rtol=1e-9)
    zm = matched_road(duration, seed=4, cutoff_cycles_per_m=RIDE_N_CUT)
    f, per = _periodogram(zm, dt)
    pick = np.unique(np.geomspace(1, f.size - 1, 40).astype(int))
    table = _ride_table(ride_table, f[pick], [0.1])["roads"]["C"]
    for k in range(4):
        np.testing.assert_allclose(per[pick, k], table["shaping_filter_psd"], rtol=1e-9)
