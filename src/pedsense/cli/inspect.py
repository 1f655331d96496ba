"""``pedsense inspect FILE``: what a recording is, how it was read, and whether to trust it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import app, check_plot_path, flags_in_errors, in_flags


def _plot(rec, out: Path) -> None:  # noqa: ANN001 - a Recording
    """The inspection figure, written staged: a full disk leaves no truncated image behind."""
    from pedsense.cli._files import write_figure
    from pedsense.recordings.plotting import inspection_figure

    write_figure(inspection_figure(rec), out, dpi=110)


@app.command("inspect")
def inspect_command(
    file: Annotated[
        Path, typer.Argument(help="Recording: a file, a zip export or an export folder.")
    ],
    format: Annotated[
        str,
        typer.Option(
            "--format",
            "-f",
            help="Force a format: auto, pedsense-csv, phyphox, sensor-logger, csv, xlsx.",
        ),
    ] = "auto",
    column: Annotated[
        str | None,
        typer.Option(
            help="Column to read: a pedsense CSV's pedestrian (number, name or short name: 2, "
            "pedestrian_2_acceleration_mps2 or pedestrian_2), or a generic CSV's vertical (or "
            "x,y,z), counted from 1 including the time column (time,ax,ay,az: az is 4)."
        ),
    ] = None,
    window: Annotated[
        tuple[float, float] | None,
        typer.Option("--window", metavar="START END",
                     help="Report on START <= t < END only, seconds on the record's own clock: "
                     "--window 12 47 or --window 12,47."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
    plot: Annotated[
        Path | None, typer.Option(help="Save a spectrogram (colour bar: PSD in dB re 1 (m/s²)²/Hz) and a Welch "
            "spectrum figure (PNG, PDF, ...), to 50 Hz or the Nyquist frequency if lower (the "
            "titles say which).")
    ] = None,
) -> None:
    """Format, device, duration, sample rate and jitter, gaps, how the vertical was obtained, and where the phone moved or stood still."""
    from pedsense.recordings.inspect import format_report, inspect_recording
    from pedsense.recordings.io import read_recording

    if plot is not None:
        check_plot_path(plot)
    with flags_in_errors():
        rec = read_recording(file, format=format, column=column)
    if window is not None:
        rec = rec.window(*window)
    report = inspect_recording(rec)
    report["notes"] = [in_flags(n) for n in report["notes"]]  # column= said as --column
    if plot is not None:
        _plot(rec, plot)
        report["plot"] = str(plot)
    if as_json:
        typer.echo(json.dumps(report, indent=2))
    else:
        typer.echo(format_report(report))
        if plot is not None:
            typer.echo(f"plot:      {plot}")
