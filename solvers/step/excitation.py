"""Real-line inputs, evaluated before a run (numpy; the kernels only see arrays):
the contact wire's height offset dz(x) along the line (``params.Irregularity``) at each
step's contact positions, the car body's prescribed motion z_b(t), z_b'(t) under the
pantograph (``params.BaseMotion``), and band-limited random realisations of both as sums of
harmonics with random phases (the spectral representation of a stationary Gaussian process,
Shinozuka & Deodatis, Appl. Mech. Rev. 44 (1991) 191).

Spectrum shapes (docs/PHYSICS.md, "Real lines"):

- contact-wire irregularity: a one-sided spatial PSD S(n) = S0 n^-2 in the wavenumber
  n = 1 / wavelength [1/m] between 1 / wavelength_max and 1 / wavelength_min, zero outside:
  the power law of waviness w = 2 of ISO 8608:2016 (road profiles) and of the long-wavelength
  asymptote of the track-irregularity spectra (FRA, the German high-speed spectra), used for
  lack of a published contact-wire PSD with its coefficients at hand; S0 is set by the rms.
- car-body motion: a displacement PSD flat between frequency_min and frequency_max
  (band-limited white displacement), S0 set by the rms.

Either realisation is N_HARMONICS cosines, one per band of equal width in log n (or log f),
at a random point of its band, with amplitude sqrt(2 S(n_k) dn_k) scaled so that the sum's
rms (sqrt(sum a_k^2 / 2)) is exactly the given rms, and a random phase; numpy's
``default_rng(seed)`` makes a seed one realisation everywhere.
"""
from __future__ import annotations

import numpy as np

from ..params import BaseMotion, Irregularity

N_HARMONICS = 128


def random_harmonics(rms: float, lo: float, hi: float, seed: int, exponent: float,
                     count: int = N_HARMONICS) -> tuple[tuple[float, float, float], ...]:
    """(amplitude, frequency, phase) of ``count`` harmonics with frequencies in [lo, hi] whose
    one-sided PSD is proportional to f^-exponent and whose sum has rms ``rms``."""
    if rms == 0.0:
        return ()
    rng = np.random.default_rng(seed)
    edges = np.geomspace(lo, hi, count + 1)
    f = edges[:-1] * (edges[1:] / edges[:-1]) ** rng.random(count)
    phase = rng.uniform(0.0, 2.0 * np.pi, count)
    a = np.sqrt(2.0 * f ** -exponent * np.diff(edges))
    a *= rms / np.sqrt(np.sum(a * a) / 2.0)
    return tuple((float(x), float(y), float(z)) for x, y, z in zip(a, f, phase))


def irregularity_at(irr: Irregularity, x: np.ndarray) -> np.ndarray:
    """dz(x) [m], positive: the wire higher than its design height."""
    x = np.asarray(x, float)
    dz = np.zeros_like(x)
    for a, lam, ph in irr.harmonics:
        dz += a * np.cos(2.0 * np.pi * x / lam + ph)
    for pos, length, a in irr.local:
        r = x - pos
        inside = np.abs(r) <= 0.5 * length
        dz += np.where(inside, 0.5 * a * (1.0 + np.cos(2.0 * np.pi * r / length)), 0.0)
    if irr.profile_x:
        dz += np.interp(x, np.asarray(irr.profile_x, float), np.asarray(irr.profile_dz, float))
    return dz


def contact_irregularity(irr: Irregularity | None, x_start: np.ndarray, speed: float, dt: float,
                         nsteps: int) -> np.ndarray:
    """dz at each pantograph's contact point at every step (P, nsteps + 1), at the positions
    the kernels use (x_start + speed * step dt); (P, 0) without an irregularity."""
    P = len(x_start)
    if irr is None:
        return np.zeros((P, 0))
    t = np.arange(nsteps + 1) * dt
    x = np.asarray(x_start, float)[:, None] + speed * t[None, :]
    return np.ascontiguousarray(irregularity_at(irr, x))


def base_motion_at(bm: BaseMotion, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(z_b, z_b') at times t: harmonics exactly; a history linearly interpolated (held at its
    end values outside it), its velocity the interpolated central differences of the samples."""
    t = np.asarray(t, float)
    z = np.zeros_like(t)
    zd = np.zeros_like(t)
    for a, f, ph in bm.harmonics:
        w = 2.0 * np.pi * f
        z += a * np.cos(w * t + ph)
        zd -= a * w * np.sin(w * t + ph)
    if bm.history_t:
        ht = np.asarray(bm.history_t, float)
        hz = np.asarray(bm.history_z, float)
        z += np.interp(t, ht, hz)
        zd += np.where((t >= ht[0]) & (t <= ht[-1]), np.interp(t, ht, np.gradient(hz, ht)), 0.0)
    return z, zd
