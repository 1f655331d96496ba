"""Synthetic signals with closed-form spectra for the identification tests."""

from __future__ import annotations

import numpy as np

from pedsense.recordings.recording import Recording

FS = 100.0


def time_axis(duration_s: float, fs: float = FS) -> np.ndarray:
    return np.arange(int(round(duration_s * fs))) / fs


def recording(x: np.ndarray, fs: float = FS, **metadata) -> Recording:
    return Recording(time_s=np.arange(x.size) / fs, acceleration_mps2=x, sample_rate_hz=fs,
                     metadata=metadata, provenance={"source": "test"})


def damped_modes(t: np.ndarray, modes: list[tuple[float, float, float]]) -> np.ndarray:
    """Sum of ``a * exp(-2 pi xi f t) * sin(2 pi f t + 0.3 f)`` for (f, a, xi)."""
    x = np.zeros_like(t)
    for f, a, xi in modes:
        x += a * np.exp(-2 * np.pi * xi * f * t) * np.sin(2 * np.pi * f * t + 0.3 * f)
    return x


def walker(t: np.ndarray, pacing_hz: float, amps=(0.3, 0.08, 0.05)) -> np.ndarray:
    """Pacing harmonics k * f_p, k = 1..len(amps)."""
    return sum(a * np.sin(2 * np.pi * (k + 1) * pacing_hz * t + 0.7 * k)
               for k, a in enumerate(amps))


def moving_sensor_mode(t: np.ndarray, f_hz: float, n: int, speed_mps: float, span_m: float,
                       amp: float) -> np.ndarray:
    """What a sensor crossing at ``speed_mps`` sees of mode n: sin(n pi v t / L) cos(2 pi f t)."""
    return amp * np.sin(n * np.pi * speed_mps * t / span_m) * np.cos(2 * np.pi * f_hz * t)


def ambient_mode(seed: int, f0: float = 5.0, xi: float = 0.02, duration: float = 30.0,
                 noise: float = 0.05, rng: np.random.Generator | None = None
                 ) -> tuple[np.ndarray, float]:
    """Stationary acceleration response of one mode to white force, plus ``noise`` x its RMS of
    white noise; returns the record and the discrete filter's damped natural frequency.
    ``rng`` (else a fresh one from ``seed``) draws the force and the noise."""
    import scipy.signal as ss

    w0 = 2 * np.pi * f0
    b, a = ss.bilinear([1, 0, 0], [1, 2 * xi * w0, w0**2], fs=FS)
    rng = np.random.default_rng(seed) if rng is None else rng
    n, warm = int(duration * FS), int(20 / (xi * w0) * FS)
    x = ss.lfilter(b, a, rng.standard_normal(n + warm))[warm:]
    pole = np.roots(a)[0]
    return x + noise * np.std(x) * rng.standard_normal(n), abs(np.angle(pole)) * FS / (2 * np.pi)
