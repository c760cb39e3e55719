"""ISO 8608 road roughness: displacement PSD classes and random road profiles.

Conventions (ISO 8608:1995/2016, clause 5 and Annex C / Cebon 1999, ch. 3)
---------------------------------------------------------------------------
* Spatial frequency ``n`` in cycles/m, reference ``n0 = 0.1`` cycle/m.
* ``G_d(n)`` is the ONE-SIDED displacement PSD [m^3 = m^2/(cycle/m)], so that
  ``var(z) = integral_0^inf G_d(n) dn``.
* Class k = 1..8 (A..H): geometric-mean value ``G_d(n0) = 4**(k+1) * 1e-6 m^3``
  (A 16e-6, B 64e-6, C 256e-6, D 1024e-6, E 4096e-6, F 16384e-6, G 65536e-6, H 262144e-6),
  waviness ``w = 2``: ``G_d(n) = G_d(n0) (n/n0)**-w``.
* Temporal frequency at speed ``v``: ``f = n v``; one-sided temporal PSD ``G(f) = G_d(f/v) / v``.

Profile generation (method)
---------------------------
Sum of harmonics with uniformly distributed random phases on the FFT grid of the record
(ISO 8608 Annex / Cebon): for a record of N samples at spatial step ``dx = v dt`` and length
``L = N dx`` the harmonics are ``n_k = k / L`` with amplitudes ``A_k = sqrt(2 G_d(n_k) dn)``,
``dn = 1/L``, for ``n_min <= n_k <= n_max`` (zero elsewhere); it is evaluated exactly with one
inverse real FFT.  Hence the periodogram of the whole record equals ``G_d`` *exactly* at every
grid frequency inside the band (the PSD is exact on the grid; only the phases are random), and
the record is periodic with period L.  Deterministic given ``seed`` (``numpy.random.default_rng``).
"""
from __future__ import annotations

import numpy as np

N0 = 0.1  # reference spatial frequency [cycle/m]
WAVINESS = 2.0
CLASSES = "ABCDEFGH"
DEFAULT_WHEELBASE = 1.34 + 1.46  # l_f + l_r of the paper's vehicle [m]


def _class_index(cls) -> int:
    if isinstance(cls, str):
        c = cls.strip().upper()
        if len(c) != 1 or c not in CLASSES:
            raise ValueError(f"unknown ISO 8608 class {cls!r}; expected one of {CLASSES}")
        return CLASSES.index(c) + 1
    k = int(cls)
    if not 1 <= k <= 8:
        raise ValueError(f"ISO 8608 class index must be 1..8, got {cls!r}")
    return k


def gd_n0(cls) -> float:
    """Geometric-mean displacement PSD G_d(n0) [m^3] of class ``cls`` ('A'..'H' or 1..8)."""
    return 4.0 ** (_class_index(cls) + 1) * 1e-6


def psd_class(cls, n):
    """One-sided spatial displacement PSD G_d(n) [m^3] of the class line (w = 2) at n [cycle/m]."""
    n = np.asarray(n, dtype=float)
    return gd_n0(cls) * (n / N0) ** (-WAVINESS)


def temporal_psd(cls, f, speed):
    """One-sided temporal displacement PSD G(f) = G_d(f/v)/v [m^2/Hz] at speed v [m/s]."""
    f = np.asarray(f, dtype=float)
    return psd_class(cls, f / speed) / speed


def spatial_to_temporal(n, gd, speed):
    """Convert a spatial one-sided PSD (n [cycle/m], G_d [m^3]) to temporal (f [Hz], G [m^2/Hz])."""
    return np.asarray(n) * speed, np.asarray(gd) / speed


def spatial_profile(cls, length_samples: int, dx: float, rng, n_min=0.011, n_max=None):
    """One random-phase profile z(x_i), x_i = i dx, i < length_samples (see module doc)."""
    n_samp = int(length_samples)
    if n_samp < 2:
        raise ValueError("need at least 2 samples")
    length = n_samp * dx
    nk = np.arange(n_samp // 2 + 1) / length
    if n_max is None:
        n_max = 0.5 / dx
    band = (nk >= n_min) & (nk <= n_max) & (nk > 0)
    if n_samp % 2 == 0:
        band[-1] = False  # the Nyquist bin has no phase freedom; leave it out
    amp = np.zeros_like(nk)
    amp[band] = np.sqrt(2.0 * psd_class(cls, nk[band]) / length)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=nk.size)
    spec = amp * np.exp(1j * phase)
    # irfft(X)[i] = (1/N) sum_k ... ; a cosine of amplitude A needs X_k = A N / 2
    z = np.fft.irfft(spec * (n_samp / 2.0), n=n_samp)
    return z, spec


def road_profile(cls, speed, duration, dt, seed, tracks=4, rear_delay_wheelbase=None,
                 n_min=0.011, n_max=None):
    """Random ISO 8608 road under the wheels of a vehicle at constant speed.

    Parameters
    ----------
    cls : 'A'..'H' or 1..8
    speed : vehicle speed v [m/s]; duration [s]; dt [s] sample step.
    seed : int seed of ``numpy.random.default_rng`` (deterministic output).
    tracks : number of independent tracks (columns) when ``rear_delay_wheelbase`` is None
        (default 4 = wheels 1 FL, 2 FR, 3 RL, 4 RR, all independent: the paper's case).
    rear_delay_wheelbase : None (independent tracks), True (wheelbase 2.8 m) or a wheelbase [m]:
        then two independent tracks (left, right) are generated for the front wheels and the rear
        wheels see the same track delayed by wheelbase/speed.  The delay is applied exactly as a
        phase shift of each harmonic (the profile is periodic in the record length, so the rear
        wheels at t < delay see the end of the record: statistically equivalent).
    n_min, n_max : spatial band [cycle/m]; default n_min = 0.011, n_max = spatial Nyquist 1/(2 v dt).

    Returns
    -------
    t : (N,) time [s], N = round(duration/dt) + 1
    z : (N, tracks) road displacement [m]
    """
    if speed <= 0 or dt <= 0 or duration <= 0:
        raise ValueError("speed, duration and dt must be positive")
    rng = np.random.default_rng(seed)
    n_samp = int(round(duration / dt)) + 1
    t = np.arange(n_samp) * dt
    dx = speed * dt
    if rear_delay_wheelbase is None or rear_delay_wheelbase is False:
        z = np.column_stack([spatial_profile(cls, n_samp, dx, rng, n_min, n_max)[0]
                             for _ in range(int(tracks))])
        return t, z
    if int(tracks) != 4:
        raise ValueError("rear_delay_wheelbase needs tracks=4")
    wb = DEFAULT_WHEELBASE if rear_delay_wheelbase is True else float(rear_delay_wheelbase)
    length = n_samp * dx
    nk = np.arange(n_samp // 2 + 1) / length
    cols = [None] * 4
    for side, (front, rear) in enumerate(((0, 2), (1, 3))):
        zf, spec = spatial_profile(cls, n_samp, dx, rng, n_min, n_max)
        shifted = spec * np.exp(-2j * np.pi * nk * wb)  # z_rear(x) = z_front(x - wb)
        cols[front] = zf
        cols[rear] = np.fft.irfft(shifted * (n_samp / 2.0), n=n_samp)
    return t, np.column_stack(cols)
