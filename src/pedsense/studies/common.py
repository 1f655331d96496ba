"""Shared pieces of the figure studies: the result type, spectral measures, data writers."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.recordings.writers import atomic_write_text
from pedsense.signal.types import Spectrum
from pedsense.simulate import Simulation
from pedsense.studies.methods import hann_spectrum, local_maxima

#: a progress callback: called with no argument once per finished unit of work
Progress = Callable[[], None] | None


@dataclass
class Check:
    """One of the paper's statements tested on computed data, or a note: a statement the
    computed data cannot test (a reading of a plot, or a consequence of the set-up alone),
    shown with what was measured and counted neither as agreeing nor as differing."""

    statement: str
    #: the verdict; ``None`` for a note
    passed: bool | None
    measured: str
    #: why the computation differs from the statement, where that is known (the report shows
    #: it beside a check that differs)
    why: str = ""

    @property
    def is_note(self) -> bool:
        return self.passed is None

    @property
    def verdict(self) -> str:
        """``"agrees"``, ``"differs"`` or ``"note"``."""
        return "note" if self.passed is None else ("agrees" if self.passed else "differs")

    def to_dict(self) -> dict[str, Any]:
        return {"statement": self.statement,
                "agrees": None if self.passed is None else bool(self.passed),
                "verdict": self.verdict, "measured": self.measured,
                "why_it_may_differ": self.why}


def count_checks(checks: Sequence[Check]) -> tuple[int, int, int]:
    """(agreeing, checks, notes) of ``checks``; notes are not checks."""
    agree = sum(c.passed is True for c in checks)
    notes = sum(c.is_note for c in checks)
    return agree, len(checks) - notes, notes


@dataclass
class StudyResult:
    """What one study produced: files, findings (numbers) and checks against the paper."""

    name: str
    title: str
    paper_statement: str
    findings: dict[str, Any] = field(default_factory=dict)
    checks: list[Check] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)

    def check(self, statement: str, passed: bool, measured: str, why: str = "") -> None:
        """Record a check; ``why``: what is known of why the computation can differ from the
        statement (shown in the report where it does)."""
        self.checks.append(Check(statement, bool(passed), measured, why))

    def note(self, statement: str, measured: str) -> None:
        """Record a statement the computed data cannot test, with what was measured and why
        it cannot test it (``measured``); the report shows it as a note, not a verdict."""
        self.checks.append(Check(statement, None, measured))

    @property
    def agrees(self) -> bool:
        return all(c.passed for c in self.checks if not c.is_note)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "title": self.title,
            "paper_statement": self.paper_statement,
            "findings": _jsonable(self.findings),
            "checks": [c.to_dict() for c in self.checks],
            "files": [p.name for p in self.files],
        }


def _jsonable(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.bool_ | bool):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating | float):
        v = float(x)
        return None if not math.isfinite(v) else v
    return x


# ------------------------------------------------------------------ spectral measures
def spectra_of(sim: Simulation, pedestrian: int = 0, station: int | None = 0,
               ) -> tuple[Spectrum, Spectrum | None]:
    """Hann spectra (paper method) of a pedestrian's phone and of a bridge station."""
    ped = hann_spectrum(sim.pedestrian_acceleration_mps2[pedestrian], sim.sample_rate_hz)
    br = None
    if station is not None and sim.bridge_acceleration_mps2.shape[0] > station:
        br = hann_spectrum(sim.bridge_acceleration_mps2[station], sim.sample_rate_hz)
    return ped, br


def peak_amplitude(spec: Spectrum, f_hz: float, half_width_hz: float | None = None) -> float:
    """Largest spectral amplitude within ``f ± half_width`` (default ±2 bins); NaN beyond Nyquist."""
    if f_hz >= spec.nyquist_hz:
        return float("nan")
    hw = 2.0 * spec.resolution_hz if half_width_hz is None else half_width_hz
    f = spec.frequency_hz
    m = (f >= f_hz - hw) & (f <= f_hz + hw)
    return float(spec.amplitude[m].max()) if m.any() else float("nan")


def local_floor(spec: Spectrum, f_hz: float, half_width_hz: float = 1.5,
                exclude_hz: float | None = None) -> float:
    """Median amplitude in ``f ± half_width`` excluding ``f ± exclude`` (default 4 bins)."""
    f = spec.frequency_hz
    ex = 4.0 * spec.resolution_hz if exclude_hz is None else exclude_hz
    m = (np.abs(f - f_hz) <= half_width_hz) & (np.abs(f - f_hz) > ex)
    return float(np.median(spec.amplitude[m])) if m.any() else float("nan")


def peak_snr_db(spec: Spectrum, f_hz: float, half_width_hz: float | None = None,
                damping_ratio: float = 0.0) -> float:
    """Peak amplitude near ``f`` over the local median floor, in dB (NaN beyond Nyquist).

    ``damping_ratio`` ξ of the mode at ``f``: a mode whose half-power half-width ξ f is
    wider than two bins is a broad bump, and the default floor (0.18-1.5 Hz away at
    Δf = 1/22 Hz) would lie inside it, so that the mode is compared with its own skirt (a
    noise-free mode of ξ = 1.9 % at 32 Hz would score about 5 dB). For such a mode the level
    is the median amplitude within ``f ± ξ f`` and the floor the median within 4 ξ f to
    4 ξ f + 1.5 Hz on either side (an isolated noise-free mode then scores about 13.5 dB:
    a broad bump never stands as far out of its surroundings as a narrow line).
    """
    if f_hz >= spec.nyquist_hz:
        return float("nan")
    h = float(damping_ratio) * f_hz
    if h > 2.0 * spec.resolution_hz:
        d = np.abs(spec.frequency_hz - f_hz)
        inner, outer = d <= h, (d > 4.0 * h) & (d <= 4.0 * h + 1.5)
        if not (inner.any() and outer.any()):
            return float("nan")
        a, fl = float(np.median(spec.amplitude[inner])), float(np.median(spec.amplitude[outer]))
    else:
        a = peak_amplitude(spec, f_hz, half_width_hz)
        fl = local_floor(spec, f_hz)
    if not (np.isfinite(a) and np.isfinite(fl) and fl > 0):
        return float("nan")
    return float(20.0 * np.log10(a / fl))


def isolated_mode_snr_db(spec: Spectrum, f_hz: float, damping_ratio: float) -> float:
    """:func:`peak_snr_db` of a noise-free mode alone on ``spec``'s frequency grid: the
    acceleration response |f² / (f₀² − f² + 2iξ f₀ f)| of a mode at ``f_hz`` with
    ``damping_ratio`` to a white force. The most a mode of that width can score; a broad bump
    scores far less than a narrow line (about 13 dB at ξ = 1.9 %, 32 Hz, Δf = 1/22 Hz)."""
    f = spec.frequency_hz
    a = f**2 / np.hypot(f_hz**2 - f**2, 2.0 * damping_ratio * f_hz * f)
    alone = Spectrum(f, a, spec.resolution_hz, spec.bin_spacing_hz, spec.kind, spec.window,
                     spec.sample_rate_hz, spec.n_samples)
    return peak_snr_db(alone, f_hz, damping_ratio=damping_ratio)


def prominence_db(spec: Spectrum, f_hz: float, half_width_hz: float = 0.3,
                  offset_hz: float = 1.0) -> float:
    """Is there a peak at ``f``? Max in ``f ± hw`` over the geometric mean of the maxima of
    equal windows centred at ``f ± offset`` (dB). Maxima of noise compare like with like,
    so a featureless spectrum scores about 0 dB; a smooth slope cancels out in the
    geometric mean.
    """
    f, a = spec.frequency_hz, spec.amplitude

    def mx(c: float) -> float:
        m = np.abs(f - c) <= half_width_hz
        return float(a[m].max()) if m.any() else float("nan")

    centre, left, right = mx(f_hz), mx(f_hz - offset_hz), mx(f_hz + offset_hz)
    return float(20.0 * np.log10(centre / np.sqrt(left * right)))


def hump_pair(spec: Spectrum, f_hz: float, split_hz: float) -> dict[str, Any] | None:
    """The two highest local maxima within ``f ± (split + 2 Δf)`` and the trough between them."""
    f, a = spec.frequency_hz, spec.amplitude
    half = split_hz + 2.0 * spec.resolution_hz
    pk = local_maxima(a)
    pk = pk[(f[pk] >= f_hz - half) & (f[pk] <= f_hz + half)]
    if pk.size < 2:
        return None
    two = np.sort(pk[np.argsort(a[pk])[-2:]])
    trough = float(a[two[0]:two[1] + 1].min())
    return {
        "left_hz": float(f[two[0]]), "right_hz": float(f[two[1]]),
        "midpoint_hz": float(f[two].mean()),
        "half_split_hz": float(0.5 * (f[two[1]] - f[two[0]])),
        "theory_half_split_hz": float(split_hz),
        "left_amplitude": float(a[two[0]]), "right_amplitude": float(a[two[1]]),
        "trough_amplitude": trough,
        "straddles_mode": bool(f[two[0]] < f_hz < f[two[1]]),
    }


# ------------------------------------------------------------------ writers
def write_json(path: Path, data: Any) -> Path:
    atomic_write_text(path, json.dumps(_jsonable(data), indent=2) + "\n")
    return path


def write_columns(path: Path, columns: Mapping[str, Sequence[Any] | np.ndarray]) -> Path:
    """A CSV of equal-length columns (header row first)."""
    import pandas as pd

    df = pd.DataFrame({k: np.asarray(v) for k, v in columns.items()})
    atomic_write_text(path, df.to_csv(index=False, float_format="%.8g"))
    return path


def write_spectra(path: Path, spectra: Mapping[str, Spectrum], fmax_hz: float | None = None) -> Path:
    """Long-format CSV ``series, frequency_hz, amplitude_mps2`` of several spectra."""
    import pandas as pd

    parts = []
    for name, s in spectra.items():
        m = np.ones(s.frequency_hz.size, bool) if fmax_hz is None else s.frequency_hz <= fmax_hz
        parts.append(pd.DataFrame({"series": name, "frequency_hz": s.frequency_hz[m],
                                   "amplitude_mps2": s.amplitude[m]}))
    atomic_write_text(path, pd.concat(parts).to_csv(index=False, float_format="%.8g"))
    return path


# ------------------------------------------------------------------ performance
def limit_blas_threads(n: int = 1) -> int:
    """Limit the BLAS thread pools already loaded by numpy/scipy to ``n`` threads.

    The studies run many small fits; on a busy 2-core machine OpenBLAS's
    spinning worker threads make each fit an order of magnitude slower.
    Returns how many libraries were limited. Also sets the environment
    variables so that spawned worker processes start limited.
    """
    from threadpoolctl import threadpool_info, threadpool_limits

    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, str(n))
    threadpool_limits(limits=n, user_api="blas")  # stays in force (not used as a context)
    return sum(1 for lib in threadpool_info() if lib.get("user_api") == "blas")


def _init_worker() -> None:
    limit_blas_threads(1)


_PRELOAD = ["numpy", "scipy.signal", "scipy.optimize", "pandas", "matplotlib.pyplot",
            "pedsense.simulate", "pedsense.signal", "pedsense.studies.registry",
            "pedsense.studies.sweep"]


def process_pool(workers: int):
    """A ``ProcessPoolExecutor`` of ``workers`` local processes with single-threaded BLAS.

    Uses a ``forkserver`` where available: the server imports pedsense once and
    forks clean, single-threaded workers from it (forking the caller directly
    would copy its progress-bar thread and locks). Elsewhere the platform default.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    limit_blas_threads(1)  # also sets the environment the server and workers inherit
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(_PRELOAD)
    else:
        ctx = multiprocessing.get_context()
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker)
