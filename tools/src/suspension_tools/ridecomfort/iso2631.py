"""ISO 2631-1:1997 frequency weightings Wk (vertical z) and Wd (horizontal x/y).

Definition: ISO 2631-1:1997 Annex A.  The same parameters are tabulated in ISO 8041; checked
against that table as reproduced in the Larson Davis HVM200 Reference Manual, Table 3.1
("Parameters and transfer functions of the frequency weightings (source: ISO 8041)"), which lists
for Wk: f1 0.4, Q1 1/sqrt2, f2 100, Q2 1/sqrt2,
f3 12.5, f4 12.5, Q4 0.63, f5 2.37, Q5 0.91, f6 3.35, Q6 0.91; for Wd: f1 0.4, f2 100,
f3 2, f4 2, Q4 0.63, no upward step (f5 = f6 = inf)), with w_i = 2 pi f_i:

  band-limiting high-pass  H_h(s) = s^2 / (s^2 + w1 s/Q1 + w1^2)
  band-limiting low-pass   H_l(s) = w2^2 / (s^2 + w2 s/Q2 + w2^2)
  a-v transition           H_t(s) = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
  upward step              H_s(s) = (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2)
  W(s) = H_h H_l H_t H_s   (H_s = 1 for Wd)

(H_s as written has H_s(0) = (f5/f6)^2 ~ 0.5 and H_s(inf) = 1; this is the form whose magnitude
reproduces Table 3 of ISO 2631-1, e.g. Wk(1 Hz) = 0.482.)

Digital filters: each 2nd-order section is mapped with the bilinear transform with frequency
pre-warping (Rimell & Mansfield 2007, "Design of digital filters for frequency weightings
required for risk assessments of workers exposed to vibration", Ind. Health 45:512-519).
Pre-warp frequencies: f1, f2 and f6 at their own section frequency; the a-v transition at
50 Hz (its -20 dB/decade asymptote dominates the 12.5-80 Hz bands; pre-warping there halves the
warping error against pre-warping at f4).  Result at fs = 1000 Hz: max |digital/analogue - 1|
over the one-third-octave bands 0.5-80 Hz is 0.64 % (Wk) and 0.84 % (Wd).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

_SQ = 1.0 / math.sqrt(2.0)

#: Parameters of ISO 2631-1:1997 Annex A (Table A.1) / ISO 8041. None = stage absent.
PARAMS = {
    "Wk": dict(f1=0.4, q1=_SQ, f2=100.0, q2=_SQ, f3=12.5, f4=12.5, q4=0.63,
               f5=2.37, q5=0.91, f6=3.35, q6=0.91),
    "Wd": dict(f1=0.4, q1=_SQ, f2=100.0, q2=_SQ, f3=2.0, f4=2.0, q4=0.63,
               f5=None, q5=None, f6=None, q6=None),
}

# pre-warp frequency [Hz] per section of the digital design (None = the section's own w0)
_PREWARP = {"highpass": None, "lowpass": None, "av": 50.0, "step": None}


def _name(weighting) -> str:
    w = str(weighting).strip().capitalize()
    if w not in PARAMS:
        raise ValueError(f"unknown weighting {weighting!r}; expected 'Wk' or 'Wd'")
    return w


def sections(weighting):
    """Second-order sections of the analogue weighting.

    Returns a list of ``(kind, (b2, b1, b0), w0, q)``: H(s) = (b2 s^2 + b1 s + b0)/(s^2 + w0 s/q + w0^2).
    """
    p = PARAMS[_name(weighting)]
    tp = 2.0 * math.pi
    w1, w2, w3, w4 = tp * p["f1"], tp * p["f2"], tp * p["f3"], tp * p["f4"]
    out = [
        ("highpass", (1.0, 0.0, 0.0), w1, p["q1"]),
        ("lowpass", (0.0, 0.0, w2 * w2), w2, p["q2"]),
        ("av", (0.0, w4 * w4 / w3, w4 * w4), w4, p["q4"]),
    ]
    if p["f5"] is not None:
        w5, w6 = tp * p["f5"], tp * p["f6"]
        out.append(("step", (1.0, w5 / p["q5"], w5 * w5), w6, p["q6"]))
    return out


def transfer_function(weighting):
    """Analogue W(s) as (num, den), descending powers of s (numpy arrays)."""
    num, den = np.array([1.0]), np.array([1.0])
    for _, b, w0, q in sections(weighting):
        num = np.polymul(num, b)
        den = np.polymul(den, [1.0, w0 / q, w0 * w0])
    return np.trim_zeros(num, "f"), den


def freq_response(f, weighting):
    """Complex W(j 2 pi f) of the analogue weighting, f in Hz."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    h = np.ones_like(s)
    for _, b, w0, q in sections(weighting):
        h = h * np.polyval(b, s) / np.polyval([1.0, w0 / q, w0 * w0], s)
    return h


def freq_weight(f, weighting):
    """|W(j 2 pi f)| of the analogue weighting (for analytic evaluation), f in Hz."""
    return np.abs(freq_response(f, weighting))


def digital_sos(weighting, fs):
    """Digital weighting filter at sample rate fs [Hz] as scipy second-order sections (n, 6).

    Bilinear transform per section with pre-warping (see module doc).  Needs fs > 250 Hz so the
    100 Hz band-limiting low-pass stays clear of Nyquist.
    """
    fs = float(fs)
    if fs <= 250.0:
        raise ValueError("digital ISO 2631 weighting needs fs > 250 Hz")
    rows = []
    for kind, b, w0, q in sections(weighting):
        fp = _PREWARP[kind]
        wp = w0 if fp is None else 2.0 * math.pi * fp
        wp = min(wp, 2.0 * math.pi * 0.45 * fs)
        fs_eff = wp / (2.0 * math.tan(wp / (2.0 * fs)))
        bz, az = signal.bilinear(b, [1.0, w0 / q, w0 * w0], fs=fs_eff)
        bz = np.concatenate([np.zeros(3 - len(bz)), bz])
        rows.append(np.concatenate([bz / az[0], az / az[0]]))
    return np.array(rows)


def digital_freq_weight(f, weighting, fs):
    """|H(e^{j 2 pi f / fs})| of the digital filter from :func:`digital_sos`."""
    _, h = signal.sosfreqz(digital_sos(weighting, fs), worN=np.asarray(f, dtype=float), fs=fs)
    return np.abs(h)


def weight(signal_in, fs, weighting, axis=0):
    """Frequency-weighted time signal (digital filter, zero initial state, causal)."""
    return signal.sosfilt(digital_sos(weighting, fs), np.asarray(signal_in, dtype=float), axis=axis)


def rms(x, axis=0):
    """Root mean square along ``axis``."""
    x = np.asarray(x, dtype=float)
    return np.sqrt(np.mean(x * x, axis=axis))


def weighted_rms(signal_in, fs, weighting, discard=0.0, axis=0):
    """ISO 2631-1 frequency-weighted RMS a_w (eq. 1) of an acceleration record [m/s^2].

    ``discard`` seconds at the start are left out of the mean (filter start-up transient; the
    0.4 Hz high-pass has a time constant of about 0.6 s).  No multiplying factor k is applied.
    """
    y = weight(signal_in, fs, weighting, axis=axis)
    n0 = int(round(discard * fs))
    y = np.moveaxis(y, axis, 0)[n0:]
    return rms(y, axis=0)


def welch_psd(x, fs, nperseg=None, axis=0, **kw):
    """One-sided Welch PSD (scipy.signal.welch): Hann window, 50 % overlap, mean detrend.

    Default ``nperseg``: the largest power of two <= len/8 (at least 256 or len), i.e. about
    15 averages. Returns (f, Pxx) with ``integral Pxx df = var(x)``.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[axis]
    if nperseg is None:
        nperseg = min(n, max(256, 2 ** int(math.floor(math.log2(max(n // 8, 1))))))
    kw.setdefault("window", "hann")
    kw.setdefault("detrend", "constant")
    return signal.welch(x, fs=fs, nperseg=nperseg, axis=axis, **kw)


def band_mean(f, psd, f_lo, f_hi, axis=-1):
    """Mean of ``psd`` over the bins with f_lo <= f < f_hi (raises if the band is empty)."""
    f = np.asarray(f)
    sel = (f >= f_lo) & (f < f_hi)
    if not np.any(sel):
        raise ValueError(f"no frequency bin in [{f_lo}, {f_hi})")
    return np.mean(np.compress(sel, np.asarray(psd), axis=axis), axis=axis)
