"""A bridge's status from the store: consensus modes, per-window tracking, flags, history plot.

:func:`bridge_status` reads the bridge's peaks in one bulk query
(:meth:`pedsense.store.Store.peaks_frame`), votes the consensus of all its
recordings and tracks the windows (:func:`pedsense.crowd.tracking.track`). It
returns a JSON-ready dict; :func:`save_tracking` stores the per-window
consensus in the store's history tables; :func:`plot_history` draws it.
"""

from __future__ import annotations

import os
from datetime import datetime
from pathlib import Path
from typing import Any

from pedsense.crowd.aggregate import CrowdPeaks, consensus
from pedsense.crowd.start_times import FILE_TIME_SOURCES, MTIME_SOURCE
from pedsense.crowd.tracking import (
    NOT_FOUND,
    TOO_FEW,
    Tracking,
    check_flag_settings,
    parse_scheme,
    track,
)

__all__ = ["FILE_TIME_SOURCES", "MTIME_SOURCE", "bridge_status", "plot_history", "save_tracking"]


def bridge_status(
    store: Any,
    bridge: str,
    *,
    scheme: str = "week",
    baseline: tuple[datetime, datetime] | int | None = None,
    k_sigma: float = 3.0,
    threshold_pct: float = 0.5,
    min_window_recordings: int = 5,
    since: datetime | None = None,
    until: datetime | None = None,
    **consensus_kwargs: Any,
) -> tuple[dict[str, Any], Tracking | None]:
    """Status of ``bridge``: ``{"bridge", "span_m", "recordings", "modes", "flags", ...}``.

    ``modes`` (ascending) is the consensus of all the bridge's recordings in
    ``[since, until)``; ``windows`` and ``flags`` come from tracking them
    per ``scheme`` window against the ``baseline``. The all-time modes use the
    consensus's one-sided likelihood (fixed pedestrians' estimates as soft lower
    bounds), as do the windows (see :func:`pedsense.crowd.tracking.track`).
    Where the bridge's mass per length is stored, its modal mass m L / 2 goes to the
    likelihood (``modal_mass_kg``; a caller's value, including ``None``, wins).
    ``start_time_sources`` counts the recordings by where their start time came from
    (:meth:`pedsense.store.Store.start_time_sources`), and ``start_times_from_file_mtime``
    is how many of them have a file's time for a start time (no clock of their own: a file's
    modification time or a zip member's own time, :data:`FILE_TIME_SOURCES`): their windows
    are only as right as those times.
    """
    parse_scheme(scheme)
    check_flag_settings(k_sigma, threshold_pct)
    b = store.get_bridge(bridge)
    if "modal_mass_kg" not in consensus_kwargs and b.modal_mass_kg is not None:
        consensus_kwargs["modal_mass_kg"] = b.modal_mass_kg
    frame = store.peaks_frame(b.name, since=since, until=until)
    sources = store.start_time_sources(b.name, since=since, until=until)
    peaks = CrowdPeaks.from_frame(frame)
    cons = consensus(peaks, **consensus_kwargs)
    out: dict[str, Any] = {
        "bridge": b.name,
        "span_m": b.span_m,
        "mass_per_length_kgm": b.mass_per_length_kgm,
        # what the likelihood used (the other estimators ignore it)
        "modal_mass_kg": (consensus_kwargs.get("modal_mass_kg")
                          if consensus_kwargs.get("estimator", "one-sided") == "one-sided"
                          else None),
        "recordings": int(frame.n_recordings),
        "start_time_sources": sources,
        "start_times_from_file_mtime": sum(int(sources.get(s, 0)) for s in FILE_TIME_SOURCES),
        "modes": [m.to_dict() for m in cons.modes],
        "tolerance_rel": cons.tolerance_rel,
        "flags": [],
        "windows": [],
        "baseline": None,
    }
    if frame.n_recordings == 0:
        return out, None
    tr = track(frame, scheme=scheme, baseline=baseline, k_sigma=k_sigma,
               threshold_pct=threshold_pct, min_window_recordings=min_window_recordings,
               **consensus_kwargs)
    d = tr.to_dict()
    out["flags"] = d["flags"]
    out["windows"] = d["windows"]
    out["baseline"] = d["baseline"]
    out["scheme"] = tr.scheme
    return out, tr


def save_tracking(store: Any, bridge: str, tracking: Tracking) -> int:
    """Store each window's consensus (history tables); returns the number of windows saved."""
    from pedsense.store import ConsensusMode

    n = 0
    for w in tracking.windows:
        modes = [
            ConsensusMode(m.frequency_hz, m.ci_hz[0], m.ci_hz[1], m.spread_hz, m.support,
                          m.recording_ids)
            for m in w.consensus.modes
        ]
        store.save_consensus(bridge, (w.window.start, w.window.end), modes,
                             scheme=tracking.scheme, n_recordings=w.n_recordings,
                             params={k: v for k, v in tracking.params.items()
                                     if isinstance(v, str | int | float | bool | None)})
        n += 1
    return n


def plot_history(tracking: Tracking, path: str | os.PathLike[str], title: str = "") -> Path:
    """Per-window consensus of each baseline mode with its CI, the baseline band and flags;
    windows not compared (too few recordings) and windows where the mode was not found are
    marked on the baseline line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = tracking.baseline.modes
    n = max(1, len(base))
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.6 * n), sharex=True, squeeze=False)
    for j in range(n):
        ax = axes[j][0]
        if not base:
            ax.text(0.5, 0.5, "no baseline modes", ha="center", transform=ax.transAxes)
            continue
        t, f, lo, hi, fl = [], [], [], [], []
        band = None
        absent: dict[str, list] = {TOO_FEW: [], NOT_FOUND: []}
        for w in tracking.windows:
            c = w.comparisons[j] if j < len(w.comparisons) else None
            if c is None:
                continue
            if band is None or not w.in_baseline:
                band = c.band_hz
            if c.frequency_hz is None:
                absent.setdefault(c.status, []).append(w.window.start + (w.window.end - w.window.start) / 2)
                continue
            m = w.consensus.nearest(c.frequency_hz)
            t.append(w.window.start + (w.window.end - w.window.start) / 2)
            f.append(c.frequency_hz)
            lo.append(c.frequency_hz - m.ci_hz[0] if m else 0.0)
            hi.append(m.ci_hz[1] - c.frequency_hz if m else 0.0)
            fl.append(c.flagged)
        ax.axhline(base[j].frequency_hz, color="k", lw=0.8, label="baseline")
        if band is not None:
            ax.axhspan(band[0], band[1], color="0.85", label="band")
        if t:
            ax.errorbar(t, f, yerr=[lo, hi], fmt="o", ms=4, color="C0", label="window consensus")
            ft = [x for x, k in zip(t, fl, strict=True) if k]
            ff = [x for x, k in zip(f, fl, strict=True) if k]
            if ft:
                ax.plot(ft, ff, "o", color="C3", ms=7, label="flagged")
        # windows without a compared mode, on the baseline line so they are seen
        for status, marker, what in ((TOO_FEW, "x", "not compared: too few recordings"),
                                     (NOT_FOUND, "v", "mode not found in window")):
            if absent.get(status):
                ax.plot(absent[status], [base[j].frequency_hz] * len(absent[status]), marker,
                        color="0.45", ms=7, ls="none", label=what)
        ax.set_ylabel(f"mode {j + 1} (Hz)")
        ax.legend(loc="best", fontsize=7)
    axes[-1][0].set_xlabel("window (UTC)")
    if tracking.windows:
        # the windows' own time span (a single point would otherwise get years of margin)
        start = min(w.window.start for w in tracking.windows)
        end = max(w.window.end for w in tracking.windows)
        axes[-1][0].set_xlim(start, end)
    if title:
        axes[0][0].set_title(title)
    fig.autofmt_xdate()
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, out)
    return out
