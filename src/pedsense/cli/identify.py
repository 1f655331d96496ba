"""``pedsense identify``: bridge frequencies from one pedestrian recording."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import (
    FLAGS,
    app,
    check_activity,
    check_plot_path,
    check_position,
    flags_in_errors,
    in_flags,
)
from pedsense.errors import InputError
from pedsense.model.limits import (
    MASS_PER_LENGTH_RANGE_KGM,
    PEDESTRIAN_MASS_RANGE_KG,
    SPAN_RANGE_M,
    SPEED_RANGE_MPS,
    check_range,
)


def _marked_peaks(ident) -> list:
    """The labelled peaks worth a marker: every one but ``unknown``, and of the ``pacing`` and
    ``hump`` peaks only the strongest per harmonic or order (a real walk has dozens of weak
    pacing peaks around each line)."""
    best: dict[tuple[str, int | None], object] = {}
    marked = []
    for p in ident.peaks:
        if p.label == "unknown":
            continue
        if p.label in ("pacing", "hump") and p.harmonic is not None:
            key = (p.label, p.harmonic if p.label == "pacing" else round(p.frequency_hz, 1))
            if key not in best or p.amplitude > best[key].amplitude:
                best[key] = p
            continue
        marked.append(p)
    return sorted(marked + list(best.values()), key=lambda p: p.frequency_hz)


def _plot_top_hz(ident) -> float:
    """Right edge of the plot: at least 25 Hz (where footbridge modes live), and far enough to
    show every bridge frequency and the strongest unlabelled peak (which the "no bridge mode"
    note cites), within the analysed band."""
    top = max([25.0, *(1.25 * f for f in ident.bridge_frequencies_hz)])
    free = [p for p in ident.peaks if p.label == "unknown"]
    if free:
        top = max(top, 1.1 * max(free, key=lambda p: p.snr).frequency_hz)
    return min(ident.spectrum.nyquist_hz, max(top, 0.0), ident.band_hz[1] * 1.05)


def _plot(ident, out: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from pedsense.cli._files import write_figure

    write_figure(identification_figure(ident, title), out, dpi=120)


#: Height (points) of the strip above the axes that holds the bridge frequencies' labels ...
MODE_LABEL_PAD_PT = 40
#: ... of which the leaders from the frame to the labels take this much.
MODE_LABEL_LEADER_PT = 6
#: Font size of those labels (points).
MODE_LABEL_FONT_PT = 8


def _mode_labels(fig, ax, freqs_hz: list[float], top_hz: float) -> None:
    """The bridge frequencies' labels above the axes, outside the curve: each one over its
    line, pushed sideways (with a leader to the line) where labels would touch."""
    if not freqs_hz:
        return
    width_in = fig.get_figwidth() * ax.get_position().width
    # a label rotated 90 degrees is a line of text wide, in axes fraction, plus a little air
    gap = 1.5 * MODE_LABEL_FONT_PT / 72.0 / width_in
    x = [f / top_hz for f in sorted(freqs_hz)]
    pos = list(x)
    for i in range(1, len(pos)):
        pos[i] = max(pos[i], pos[i - 1] + gap)
    over = pos[-1] - 1.0
    if over > 0:  # pushed past the right edge: shift the crowded run back
        pos = [p - over for p in pos]
        for i in range(len(pos) - 2, -1, -1):
            pos[i] = min(pos[i], pos[i + 1] - gap)
    # the labels stand a leader's length above the frame, the leader running down to the line
    lift = 1.0 + MODE_LABEL_LEADER_PT / 72.0 / (fig.get_figheight() * ax.get_position().height)
    for f, xf, pf in zip(sorted(freqs_hz), x, pos, strict=True):
        ax.annotate(f"{f:.3f}", xy=(xf, 1.0), xycoords="axes fraction",
                    xytext=(pf, lift), textcoords="axes fraction", annotation_clip=False,
                    rotation=90, ha="center", va="bottom", fontsize=MODE_LABEL_FONT_PT,
                    color="tab:red", arrowprops=dict(arrowstyle="-", color="tab:red", lw=0.5,
                                                     shrinkA=0, shrinkB=0))


def identification_figure(ident, title: str):
    """The ``--plot`` figure: the analysed spectrum, its noise floor and the bridge threshold
    the peaks were judged against, the labelled peaks and the bridge frequencies."""
    import matplotlib.pyplot as plt
    import numpy as np

    spec = ident.spectrum
    colors = {"bridge": "tab:red", "pacing": "tab:blue", "hump": "tab:orange",
              "pedestrian": "tab:green", "unknown": "0.6"}
    # with the pacing lines regressed out, the curve is the residual and the pacing peaks keep
    # their original amplitudes: mark those lines along the top instead of above the curve
    regressed = bool(ident.regressed_pacing_hz)
    fig, ax = plt.subplots(figsize=(10, 5))
    curve = "Hann FFT amplitude" + (" (pacing lines regressed out)" if regressed else "")
    ax.semilogy(spec.frequency_hz, spec.amplitude, lw=0.8, color="0.2", label=curve)
    if ident.noise_floor is not None and ident.bridge_threshold_db is not None:
        floor = np.asarray(ident.noise_floor)
        ax.semilogy(spec.frequency_hz, floor, lw=0.8, ls=":", color="tab:purple",
                    label="noise floor (running median)")
        ax.semilogy(spec.frequency_hz, floor * 10.0 ** (ident.bridge_threshold_db / 20.0),
                    lw=0.8, ls="--", color="tab:purple",
                    label=f"bridge threshold (floor + {ident.bridge_threshold_db:.1f} dB)")
    ax.axvspan(0, ident.band_hz[0], color="0.92", lw=0)
    ax.axvspan(ident.band_hz[1], spec.nyquist_hz, color="0.92", lw=0)
    shown: set[str] = set()
    for p in _marked_peaks(ident):
        lab = p.label if p.label not in shown else None
        shown.add(p.label)
        if regressed and p.label == "pacing":
            ax.axvline(p.frequency_hz, ymin=0.93, ymax=1.0, color=colors["pacing"], lw=2.0,
                       label="pacing line (regressed out)" if lab else None)
        else:
            ax.plot(p.frequency_hz, p.amplitude, "v", color=colors[p.label], ms=7, label=lab)
    top_hz = _plot_top_hz(ident)
    for j, f in enumerate(ident.bridge_frequencies_hz):
        ax.axvline(f, color="tab:red", lw=0.6, ls="--",
                   label="bridge frequency (mode estimate)" if j == 0 else None)
    _mode_labels(fig, ax, [f for f in ident.bridge_frequencies_hz if f <= top_hz], top_hz)
    ax.set_xlim(0, top_hz)
    ax.set_xlabel("Frequency (Hz)")
    ax.set_ylabel("Amplitude (m/s²)")
    fb = ", ".join(f"{f:.3f}" for f in ident.bridge_frequencies_hz) or "none found"
    # above the mode labels, which stand on the top edge
    ax.set_title(f"{title}: bridge frequencies (Hz) {fb}  (Δf = {ident.resolution_hz:.4f} Hz)",
                 fontsize=10, pad=MODE_LABEL_PAD_PT + 6)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    return fig


def _table(ident, title: str, notes: list[str]) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    t = Table(title=title)
    t.add_column("frequency (Hz)", justify="right")
    t.add_column("± (Hz)", justify="right")
    t.add_column("SNR (dB)", justify="right")
    t.add_column("label")
    t.add_column("k/n", justify="right")
    style = {"bridge": "bold red", "pacing": "blue", "hump": "yellow", "pedestrian": "green"}
    # a real gait labels dozens of pacing peaks (harmonics spread by a wandering cadence):
    # list the strongest per harmonic, count the rest
    best_pacing: dict[int | None, object] = {}
    for p in ident.peaks:
        if p.label == "pacing" and (p.harmonic not in best_pacing
                                    or p.snr > best_pacing[p.harmonic].snr):
            best_pacing[p.harmonic] = p
    shown = {id(p) for p in best_pacing.values()}
    hidden = 0
    for p in ident.peaks:
        if p.label == "unknown" and p.snr_db < 12.0:
            continue
        if p.label == "pacing" and id(p) not in shown:
            hidden += 1
            continue
        d = _decimals(p.uncertainty_hz)
        t.add_row(f"{p.frequency_hz:.{d}f}", f"{p.uncertainty_hz:.{d}f}", f"{p.snr_db:.1f}",
                  p.label, "" if p.harmonic is None else str(p.harmonic),
                  style=style.get(p.label))
    console.print(t)
    console.print("[dim]k/n: harmonic number k of a pacing line (0: a stride line, an odd "
                  "multiple of f_p/2), order n of a camel hump"
                  + (f"; {hidden} weaker pacing peak(s) not listed (--json lists all)" if hidden
                     else "") + "[/dim]")
    fb = ", ".join(_with_uncertainty(m.frequency_hz, m.uncertainty_hz) for m in ident.modes) \
        or "none found"
    console.print(f"bridge frequencies (Hz): [bold]{fb}[/bold]")
    if ident.modes:
        # the walkers' caveat only for a walker's record (docs/identification.md, "Noise
        # p-value": their weak modes are wrong far more often than white noise makes them)
        console.print("noise p-value: " + ", ".join(_p_text(m.noise_p_value) for m in ident.modes)
                      + "   [dim](chance that noise alone makes a peak, or a hump pair, this strong in the band "
                      "(in a record of the walker's own gait: that the gait or the phone does); "
                      + ("weak modes in a walker's record are wrong more often than it says"
                         if ident.walker_record else "a small value is necessary for trust, not "
                         "sufficient") + ")[/dim]")
        console.print("[dim](mode estimates: a random-response cluster's or a camel-hump pair's "
                      "fitted centre may differ from its highest peak in the table)[/dim]")
    if ident.empty_bridge_frequencies_hz is not None:
        console.print("estimated empty-bridge frequencies (Hz): " + ", ".join(
            f"{m.empty_bridge_frequency_hz:.4f}" if m.empty_bridge_uncertainty_hz is None
            else _with_uncertainty(m.empty_bridge_frequency_hz, m.empty_bridge_uncertainty_hz)
            for m in ident.modes if m.empty_bridge_frequency_hz is not None))
    console.print(f"pacing: {'none' if ident.pacing_hz is None else f'{ident.pacing_hz:.4f} Hz'}"
                  f"   resolution: {ident.resolution_hz:.4f} Hz"
                  f"   band: {ident.band_hz[0]:g}-{ident.band_hz[1]:g} Hz")
    for n in notes:
        console.print(f"note: {n}", style="dim", markup=False)


def _decimals(u: float) -> int:
    """Decimals that show an uncertainty ``u`` (Hz) with two significant digits: at least 4
    (0.1 mHz), at most 8; a 20-minute record's 3e-5 Hz printed as 0.0000 before."""
    import math

    if not (math.isfinite(u) and u > 0):
        return 4
    return min(8, max(4, 1 - math.floor(math.log10(u))))


def _with_uncertainty(f: float, u: float) -> str:
    """``3.5700 ± 0.0123``, both to the decimals of :func:`_decimals`."""
    d = _decimals(u)
    return f"{f:.{d}f} ± {u:.{d}f}"


def _p_text(p: float | None) -> str:
    if p is None:
        return "n/a"
    return "<0.0001" if p < 1e-4 else f"{p:.2g}"


#: The flags that read the ``--baseline`` recording: its column is ``--baseline-column``
#: (``--column`` picks FILE's).
BASELINE_FLAGS = {**FLAGS, "column": "--baseline-column"}


def _read_baseline(path: Path, format: str, column: str | None):  # noqa: ANN202 - a Recording
    """The ``--baseline`` recording, read with ``--baseline-column``: the readers' advice to
    choose a column names that flag, not ``--column`` (which picks FILE's column)."""
    from pedsense.recordings.io import read_recording

    with flags_in_errors(BASELINE_FLAGS):
        return read_recording(path, format=format, column=column)


@app.command("identify")
def identify_command(
    file: Annotated[Path, typer.Argument(help="Recording file (pedsense CSV, phone export, ...).")],
    format: Annotated[str, typer.Option("--format", "-f", help="Force a format: auto, pedsense-csv, phyphox, sensor-logger, csv, xlsx.")] = "auto",
    column: Annotated[str | None, typer.Option("--column", help="Column to read: a pedsense CSV's pedestrian (number, name or short name: 2, pedestrian_2_acceleration_mps2 or pedestrian_2), or a generic CSV's vertical (or x,y,z), counted from 1 including the time column (time,ax,ay,az: az is 4); the time column cannot be chosen.")] = None,
    activity: Annotated[str | None, typer.Option("--activity", help="standing | jumping | walking, or deck for a sensor lying on the deck or fixed to the bridge (optional hint).")] = None,
    speed: Annotated[float | None, typer.Option("--speed", help="Walking speed in m/s (hint).")] = None,
    span: Annotated[float | None, typer.Option("--span", help="Bridge span in m (hint).")] = None,
    pedestrian_mass: Annotated[float | None, typer.Option("--pedestrian-mass", help="Body mass in kg (hint).")] = None,
    position: Annotated[float | None, typer.Option("--position", help="Fixed position from the left support, m.")] = None,
    bridge_mass: Annotated[float | None, typer.Option("--bridge-mass-per-length", help="Bridge mass per length, kg/m (for the empty-bridge estimate; with --span and a standing or jumping --activity, --pedestrian-mass and --position may be left out: a prior of 45-100 kg at 15-50 % of the span stands in, its spread in the uncertainty).")] = None,
    baseline: Annotated[Path | None, typer.Option("--baseline", help="Rigid-ground recording of the same pedestrian.")] = None,
    baseline_column: Annotated[str | None, typer.Option("--baseline-column", help="Column of the --baseline file to read, as --column does for FILE (e.g. 2 or pedestrian_2 for a pedsense CSV with several pedestrians).")] = None,
    band: Annotated[tuple[float, float] | None, typer.Option("--band", metavar="LO HI", help="Analysis band in Hz: --band 1 45 or --band 1,45.")] = None,
    window: Annotated[tuple[float, float] | None, typer.Option("--window", metavar="START END", help="Analyse only START <= t < END, seconds on the record's own clock (the time axis of inspect --plot): --window 12 47 or --window 12,47. A standing, jumping or deck record's moving seconds are left out anyway.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the spectrum with its noise floor, the bridge threshold and the peaks to this image (.png, .pdf, .svg, .jpg or .jpeg); folders missing on its path are created.")] = None,
    no_metadata: Annotated[bool, typer.Option(
        "--no-metadata",
        help="Ignore the hints stored with the recording (a pedsense CSV's JSON sidecar holds "
             "the simulation's activity, speed, span and masses): a truly blind run.")] = False,
    body_filter: Annotated[bool, typer.Option(
        "--body-filter/--no-body-filter",
        help="Fit a walker's modes through the walking body's transmissibility (paper Eq. 3); "
             "--no-body-filter for a phone held or pocketed differently (--activity deck needs "
             "no filter anyway).")] = True,
) -> None:
    """Identify the footbridge's natural frequencies from a pedestrian's vertical acceleration."""
    from pedsense.recordings.io import read_recording
    from pedsense.signal import identify

    check_activity(activity)
    # the hints' ranges, said with the flags (the library names its parameters: span_m)
    for flag, value, limits, unit in (
            ("--speed", speed, SPEED_RANGE_MPS, "m/s"), ("--span", span, SPAN_RANGE_M, "m"),
            ("--pedestrian-mass", pedestrian_mass, PEDESTRIAN_MASS_RANGE_KG, "kg"),
            ("--bridge-mass-per-length", bridge_mass, MASS_PER_LENGTH_RANGE_KGM, "kg/m")):
        if value is not None:
            check_range(flag, value, limits, unit)
    check_position(position, span)
    if band is not None and not band[0] < band[1]:
        raise InputError(f"--band needs LO < HI, got {band[0]:g} {band[1]:g}")
    if plot is not None:
        check_plot_path(plot)
    with flags_in_errors():
        rec = read_recording(file, format=format, column=column)
    if window is not None:
        rec = rec.window(*window)
    if baseline_column is not None and baseline is None:
        raise InputError("--baseline-column applies to --baseline: give the baseline recording")
    base = _read_baseline(baseline, format, baseline_column) if baseline is not None else None
    if band is not None:
        from pedsense.recordings import require_bandwidth

        # names the file whose sensor is too slow; a slower --baseline is only used up to
        # its own band (identify clips it)
        require_bandwidth(rec, band[1])
    # library errors (InputError) propagate: pedsense.cli.run prints one line, exit 2
    ident = identify(
        rec, activity=activity, speed_mps=speed, span_m=span,
        pedestrian_mass_kg=pedestrian_mass, position_m=position,
        bridge_mass_per_length_kgm=bridge_mass, baseline=base,
        band_hz=band if band is not None else (1.0, None), body_filter=body_filter,
        use_metadata=not no_metadata,
    )
    # what the readers found doubtful in the files (a cut-off last line, a sidecar that does
    # not fit the record) comes first among the notes
    # (the library's notes name its parameters, column= or activity=: said as the flags here)
    reader_notes = [in_flags(n) for n in rec.metadata.get("notes", [])]
    if base is not None:
        reader_notes += [f"baseline: {in_flags(n, BASELINE_FLAGS)}"
                         for n in base.metadata.get("notes", [])]
    notes = reader_notes + [in_flags(n) for n in ident.notes]
    if plot is not None:
        _plot(ident, plot, Path(file).name)
    if as_json:
        result = ident.to_dict()
        result["notes"] = notes
        typer.echo(json.dumps(result, indent=2))
    else:
        _table(ident, f"pedsense identify: {Path(file).name}", notes)
        if plot is not None:
            typer.echo(f"spectrum plot written to {plot}")
