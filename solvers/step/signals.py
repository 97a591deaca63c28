"""Post-processing of the contact force: EN 50317/50318 statistics and EN 50367 checks.

Filter: Butterworth low-pass of the given order at the cut-off (default 4th order, 20 Hz)
applied forward and backward (``scipy.signal.sosfiltfilt``): zero phase, so the filtered
force is not delayed against the position; the magnitude response is the square of the
single-pass Butterworth (-6 dB at the cut-off).
"""
from __future__ import annotations

import numpy as np
from scipy import signal

def lowpass(x: np.ndarray, dt: float, cutoff_hz: float = 20.0, order: int = 4) -> np.ndarray:
    fs = 1.0 / dt
    if cutoff_hz >= 0.5 * fs:
        return np.array(x, float)
    sos = signal.butter(order, cutoff_hz, btype="low", fs=fs, output="sos")
    return signal.sosfiltfilt(sos, x)


def loss_events(raw: np.ndarray) -> tuple[float, int]:
    """(percentage of samples without contact, number of separate losses)."""
    lost = raw <= 0.0
    if lost.size == 0:
        return 0.0, 0
    starts = np.count_nonzero(lost[1:] & ~lost[:-1]) + int(lost[0])
    return 100.0 * np.count_nonzero(lost) / lost.size, int(starts)


def contact_statistics(filtered: np.ndarray, raw: np.ndarray, height: np.ndarray) -> dict:
    """Statistics over one analysis window: forces in N, heights in m (reported in mm).
    ``height``: the contact point's vertical position, the wire's displaced height plus the
    contact-wire irregularity dz(x) it follows (``results.result``); RVPCP is its range."""
    mean = float(np.mean(filtered))
    std = float(np.std(filtered))
    pct, count = loss_events(raw)
    return {
        "mean": mean,
        "std": std,
        "stat_max": mean + 3 * std,
        "stat_min": mean - 3 * std,
        "max": float(np.max(filtered)),
        "min": float(np.min(filtered)),
        "contact_loss_pct": pct,
        "contact_loss_count": count,
        "rvpcp_mm": 1e3 * float(np.max(height) - np.min(height)),
    }
