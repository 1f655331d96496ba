"""A bridge's status from the store: consensus modes, per-window tracking, flags, history plot.

:func:`bridge_status` reads the bridge's peaks in one bulk query
(:meth:`pedsense.store.Store.peaks_frame`), votes the consensus of all its
recordings and tracks the windows (:func:`pedsense.crowd.tracking.track`). It
returns a :class:`BridgeStatus` (``to_dict()``: what ``bridge status --json`` prints);
:func:`save_tracking` stores the per-window consensus in the store's history tables;
:func:`history_figure` draws it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from datetime import datetime
from typing import Any

from pedsense.crowd.aggregate import Consensus, CrowdMode, CrowdPeaks, consensus
from pedsense.crowd.start_times import FILE_TIME_SOURCES, MTIME_SOURCE
from pedsense.crowd.tracking import (
    NOT_FOUND,
    TOO_FEW,
    Flag,
    Tracking,
    check_flag_settings,
    parse_scheme,
    track,
)

__all__ = ["FILE_TIME_SOURCES", "HISTORY_COLUMNS", "MTIME_SOURCE", "BridgeStatus",
           "bridge_status", "history_figure", "history_rows", "save_tracking"]


@dataclass(frozen=True)
class BridgeStatus:
    """What :func:`bridge_status` found for one bridge.

    Attributes
    ----------
    bridge, span_m, mass_per_length_kgm
        The bridge as stored (its name as the store spells it).
    modal_mass_kg
        The modal mass the one-sided likelihood used (``None``: blind, or another estimator).
    recordings
        Recordings in the period asked for.
    start_time_sources
        Those recordings counted by where their start time came from
        (:meth:`pedsense.store.Store.start_time_sources`).
    start_times_from_file_mtime
        How many of them have a file's time for a start time (:data:`FILE_TIME_SOURCES`).
    consensus
        The consensus of all of them (:func:`pedsense.crowd.consensus`), before and after any
        shift: no monitoring result.
    tracking
        The per-window consensus, baseline and flags (:func:`pedsense.crowd.track`); ``None``
        without recordings.
    """

    bridge: str
    span_m: float
    mass_per_length_kgm: float | None
    modal_mass_kg: float | None
    recordings: int
    start_time_sources: dict[str, int]
    start_times_from_file_mtime: int
    consensus: Consensus
    tracking: Tracking | None

    @property
    def modes(self) -> tuple[CrowdMode, ...]:
        """The all-time consensus modes, ascending."""
        return self.consensus.modes

    @property
    def flags(self) -> tuple[Flag, ...]:
        """The tracking's flags (none without recordings)."""
        return () if self.tracking is None else self.tracking.flags

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``{"bridge", "span_m", "recordings", "modes", "flags", "windows",
        "baseline", ...}``, what ``pedsense bridge status --json`` prints."""
        out: dict[str, Any] = {
            "bridge": self.bridge,
            "span_m": self.span_m,
            "mass_per_length_kgm": self.mass_per_length_kgm,
            "modal_mass_kg": self.modal_mass_kg,
            "recordings": self.recordings,
            "start_time_sources": dict(self.start_time_sources),
            "start_times_from_file_mtime": self.start_times_from_file_mtime,
            "modes": [m.to_dict() for m in self.consensus.modes],
            "tolerance_rel": self.consensus.tolerance_rel,
            "flags": [],
            "windows": [],
            "baseline": None,
        }
        if self.tracking is not None:
            d = self.tracking.to_dict()
            out["flags"] = d["flags"]
            out["windows"] = d["windows"]
            out["baseline"] = d["baseline"]
            out["scheme"] = self.tracking.scheme
        return out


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
    baseline_from_all: bool = False,
    **consensus_kwargs: Any,
) -> BridgeStatus:
    """Status of ``bridge``: a :class:`BridgeStatus` (``.to_dict()``: ``{"bridge", "span_m",
    "recordings", "modes", "flags", ...}``).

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

    With ``baseline_from_all`` (what ``bridge status --since/--until`` does), the windows are
    tracked over all the bridge's recordings before ``until``, so the baseline stays the first
    windows of its history (or ``baseline``), and only the windows that overlap ``[since,
    until)`` and their flags are kept: "what happened since July, against my baseline".
    Without it the recordings before ``since`` are left out of the tracking too, and the
    baseline is the first windows from ``since``.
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
    status = BridgeStatus(
        bridge=b.name, span_m=b.span_m, mass_per_length_kgm=b.mass_per_length_kgm,
        # what the likelihood used (the other estimators ignore it)
        modal_mass_kg=(consensus_kwargs.get("modal_mass_kg")
                       if consensus_kwargs.get("estimator", "one-sided") == "one-sided" else None),
        recordings=int(frame.n_recordings), start_time_sources=dict(sources),
        start_times_from_file_mtime=sum(int(sources.get(s, 0)) for s in FILE_TIME_SOURCES),
        consensus=cons, tracking=None)
    if frame.n_recordings == 0:
        return status
    restricted = since is not None or until is not None
    tr = track(store.peaks_frame(b.name, until=until) if baseline_from_all and restricted
               else frame,
               scheme=scheme, baseline=baseline, k_sigma=k_sigma,
               threshold_pct=threshold_pct, min_window_recordings=min_window_recordings,
               **consensus_kwargs)
    if baseline_from_all and restricted:
        tr = _only_between(tr, since, until)
    return replace(status, tracking=tr)


#: Columns of :func:`history_rows` (``bridge status --csv``), in order.
HISTORY_COLUMNS = ("window_start", "window_end", "n_recordings", "in_baseline", "mode",
                   "baseline_hz", "frequency_hz", "shift_pct", "z", "band_low_hz",
                   "band_high_hz", "flagged", "support", "status")


def history_rows(tracking: Tracking) -> list[dict[str, Any]]:
    """One row per window and baseline mode (mode from 1): the window, its recordings, the
    mode's frequency in it and its shift from the baseline, the band, whether it was flagged
    and why not compared (``status``, :mod:`pedsense.crowd.tracking`); for a spreadsheet.
    Columns :data:`HISTORY_COLUMNS`; a value that is not there (a mode not found) is None."""
    rows = []
    for w in tracking.windows:
        for j, c in enumerate(w.comparisons):
            rows.append(dict(zip(HISTORY_COLUMNS, (
                w.window.start.isoformat(), w.window.end.isoformat(), w.n_recordings,
                w.in_baseline, j + 1, c.baseline_hz, c.frequency_hz, c.shift_pct, c.z,
                c.band_hz[0], c.band_hz[1], c.flagged, c.support, c.status), strict=True)))
    return rows


def _only_between(tr: Tracking, since: datetime | None, until: datetime | None) -> Tracking:
    """``tr`` with only the windows that overlap ``[since, until)``, and their flags."""
    def keep(w: Any) -> bool:
        return (since is None or w.end > since) and (until is None or w.start < until)

    return replace(tr, windows=tuple(r for r in tr.windows if keep(r.window)),
                   flags=tuple(f for f in tr.flags if keep(f.window)))


def save_tracking(store: Any, bridge: str, tracking: Tracking, *,
                  only_changed: bool = True) -> int:
    """Store each window's consensus (history tables); returns the number of windows saved.

    ``only_changed``: a window whose latest saved result (same scheme and span) has the same
    modes, recording count and parameters is not saved again, so running ``bridge status
    --save`` every day adds the windows that changed, not a copy of the whole history."""
    from pedsense.store import ConsensusMode

    latest = {}
    if only_changed:
        latest = {(c.window.start, c.window.end): c
                  for c in store.consensus_history(bridge, scheme=tracking.scheme)}
    params = {k: v for k, v in tracking.params.items()
              if isinstance(v, str | int | float | bool | None)}
    n = 0
    for w in tracking.windows:
        modes = [
            ConsensusMode(m.frequency_hz, m.ci_hz[0], m.ci_hz[1], m.spread_hz, m.support,
                          m.recording_ids)
            for m in w.consensus.modes
        ]
        before = latest.get((w.window.start, w.window.end))
        if (before is not None and before.n_recordings == w.n_recordings
                and before.params == params
                and before.modes == tuple(sorted(modes, key=lambda m: m.frequency_hz))):
            continue
        store.save_consensus(bridge, (w.window.start, w.window.end), modes,
                             scheme=tracking.scheme, n_recordings=w.n_recordings,
                             params=params)
        n += 1
    return n


def history_figure(tracking: Tracking, title: str = ""):  # noqa: ANN201 - a Figure
    """Per-window consensus of each baseline mode with its CI, each compared window's band
    around the baseline, the baseline period shaded, and flags; windows not compared (too few recordings)
    and windows where the mode was not found are marked on the baseline line. One legend
    below the panels, so that no marker is hidden behind it.

    Returns the matplotlib figure; the caller saves and closes it (``pedsense bridge status
    --plot`` writes it whole or not at all, in the format its name says)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = tracking.baseline.modes
    n = max(1, len(base))
    fig, axes = plt.subplots(n, 1, figsize=(9, 2.4 * n + 1.0), sharex=True, squeeze=False)
    legend: dict[str, Any] = {}
    for j in range(n):
        ax = axes[j][0]
        if not base:
            ax.text(0.5, 0.5, "no baseline modes", ha="center", transform=ax.transAxes)
            continue
        t, f, lo, hi, fl = [], [], [], [], []
        absent: dict[str, list] = {TOO_FEW: [], NOT_FOUND: []}
        if tracking.baseline_window is not None:
            bw = tracking.baseline_window
            ax.axvspan(bw.start, bw.end, color="C0", alpha=0.12, lw=0, zorder=0,
                       label="baseline period")
        for w in tracking.windows:
            c = w.comparisons[j] if j < len(w.comparisons) else None
            if c is None:
                continue
            mid = w.window.start + (w.window.end - w.window.start) / 2
            # each compared window's own band: it depends on the window's standard error
            if not w.in_baseline and c.frequency_hz is not None:
                ax.fill_between([w.window.start, w.window.end], c.band_hz[0], c.band_hz[1],
                                color="0.86", lw=0, zorder=0.5, label="band (per window)")
            if c.frequency_hz is None:
                absent.setdefault(c.status, []).append(mid)
                continue
            m = w.consensus.nearest(c.frequency_hz)
            t.append(mid)
            f.append(c.frequency_hz)
            lo.append(c.frequency_hz - m.ci_hz[0] if m else 0.0)
            hi.append(m.ci_hz[1] - c.frequency_hz if m else 0.0)
            fl.append(c.flagged)
        ax.axhline(base[j].frequency_hz, color="k", lw=0.8, label="baseline")
        if t:
            ax.errorbar(t, f, yerr=[lo, hi], fmt="o", ms=4, color="C0", label="window consensus")
            ft = [x for x, k in zip(t, fl, strict=True) if k]
            ff = [x for x, k in zip(f, fl, strict=True) if k]
            if ft:
                ax.plot(ft, ff, "o", color="C3", ms=7, label="flagged", zorder=3)
        # windows without a compared mode, on the baseline line so they are seen
        for status, marker, what in ((TOO_FEW, "x", "not compared: too few recordings"),
                                     (NOT_FOUND, "v", "mode not found in window")):
            if absent.get(status):
                ax.plot(absent[status], [base[j].frequency_hz] * len(absent[status]), marker,
                        color="0.45", ms=7, ls="none", label=what)
        ax.set_ylabel(f"mode {j + 1} (Hz)")
        for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(label, h)
    axes[-1][0].set_xlabel("window (UTC)")
    if tracking.windows:
        # the windows' own time span (a single point would otherwise get years of margin)
        start = min(w.window.start for w in tracking.windows)
        end = max(w.window.end for w in tracking.windows)
        axes[-1][0].set_xlim(start, end)
    if title:
        axes[0][0].set_title(title)
    fig.autofmt_xdate()
    rows = 0
    if legend:
        rows = (len(legend) + 3) // 4
        fig.legend(list(legend.values()), list(legend), loc="lower center", ncol=4, fontsize=7,
                   frameon=False)
    fig.tight_layout(rect=(0, 0.2 * rows / fig.get_figheight(), 1, 1))
    return fig
