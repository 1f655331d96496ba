"""Matplotlib helpers for the studies (Agg backend, imported lazily by the studies)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.signal.types import Spectrum

DPI = 90
MODE_COLOR = "tab:red"
PACING_COLOR = "tab:green"


def plt():
    """``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as pyplot

    return pyplot


def figure(nrows: int, ncols: int, width: float = 11.0, height_per_row: float = 2.8,
           **kw: Any):
    p = plt()
    kw.setdefault("layout", "constrained")  # laid out during the one draw at save time
    fig, axes = p.subplots(nrows, ncols, figsize=(width, height_per_row * nrows),
                           squeeze=False, **kw)
    return fig, axes


#: Labels of marked lines closer than this share of the axis width are stacked, not overlaid.
LABEL_GAP = 0.04


def mark(ax, freqs: Sequence[float | None], *, prefix: str = "f_b", color: str = MODE_COLOR,
         labels: Sequence[str] | None = None, fmax: float | None = None,
         y: float = 1.0, taken: list[float] | None = None) -> None:
    """Dashed vertical lines at ``freqs`` labelled f_b1, f_b2, ... (or ``labels``).

    ``taken``: frequencies already labelled on ``ax`` (extended with these): a label closer
    than :data:`LABEL_GAP` of the axis width to one of them goes 9 points lower per such
    neighbour, so close lines (f_b1 beside 2 f_p) keep readable labels."""
    lo, hi = ax.get_xlim()
    lim = hi if fmax is None else fmax
    span = max(hi - lo, 1e-12)
    placed = taken if taken is not None else []
    for i, f in enumerate(freqs):
        if f is None or not np.isfinite(f) or f > lim:
            continue
        lab = labels[i] if labels is not None else f"${prefix[0]}_{{{prefix[2:]}{i + 1}}}$"
        ax.axvline(f, color=color, ls="--", lw=0.8, alpha=0.7)
        crowd = sum(abs(f - g) < LABEL_GAP * span for g in placed)
        ax.annotate(lab, (f, y), xycoords=("data", "axes fraction"), xytext=(2, -10 - 9 * crowd),
                    textcoords="offset points", fontsize=7, color=color)
        placed.append(f)


def spectrum_panel(ax, series: Sequence[tuple[str, Spectrum]], *, modes: Sequence[float] = (),
                   pacing: Sequence[float] = (), log: bool = False, fmax: float = 50.0,
                   fmin: float = 0.0, title: str = "") -> None:
    """Amplitude spectra (m/s²) vs frequency, bridge frequencies marked (and pacing lines)."""
    for label, s in series:
        m = (s.frequency_hz >= fmin) & (s.frequency_hz <= fmax)
        ax.plot(s.frequency_hz[m], s.amplitude[m], lw=0.8, label=label)
    if log:
        ax.set_yscale("log")
    ax.set_xlim(fmin, fmax)
    ax.set_xlabel("Frequency (Hz)")
    ax.set_ylabel("Amplitude (m/s²)" + (" [log]" if log else ""))
    taken: list[float] = []
    mark(ax, list(modes), fmax=fmax, taken=taken)
    if pacing:
        mark(ax, list(pacing), color=PACING_COLOR, fmax=fmax, y=0.9, taken=taken,
             labels=["$f_p$"] + [f"${k}f_p$" for k in range(2, len(pacing) + 1)])
    if title:
        ax.set_title(title, fontsize=9)
    if len(series) > 1:
        ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)


def time_panel(ax, t: np.ndarray, series: Sequence[tuple[str, np.ndarray]], *,
               tmax: float | None = None, ylabel: str = "Acceleration (m/s²)",
               title: str = "") -> None:
    for label, y in series:
        m = np.ones(t.size, bool) if tmax is None else t <= tmax
        ax.plot(t[m], y[m], lw=0.7, label=label)
    ax.set_xlabel("Time (s)")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    if len(series) > 1:
        ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)


def save(fig, path: Path) -> Path:
    """Save atomically (temporary file, then rename) and close the figure."""
    path.parent.mkdir(parents=True, exist_ok=True)
    import os

    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=DPI)
    plt().close(fig)
    tmp.replace(path)
    return path
