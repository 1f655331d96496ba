"""``pedsense ingest``: read, identify and store recordings of a bridge.

Thin: parse, call :func:`pedsense.crowd.pipeline.ingest_paths`, print.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import app, check_activity, check_workers
from pedsense.cli.bridge import DbOption, _no_zone_note, _open
from pedsense.crowd.start_times import (
    INGEST_TIME_SOURCE,
    MTIME_SOURCE,
    ZIP_MEMBER_LOCAL_SOURCE,
    ZIP_MEMBER_SOURCE,
)
from pedsense.errors import InputError
from pedsense.model.limits import PEDESTRIAN_MASS_RANGE_KG, check_range

INGEST_PATHS_HELP = ("Recording files, folders or zips. An app export (a phyphox or Sensor Logger "
                     "folder or zip, also one unzipped inside a folder, one zipped with its "
                     "folder, one of several export folders in a zip) is one recording. A zip "
                     "whose files all sit under one folder is read as that folder; macOS "
                     "__MACOSX/, ._* and .DS_Store members are ignored. Files "
                     "found inside a folder or zip that are plainly no recording (notes, a step "
                     "counter's log) are skipped with a line saying why; a file named here is "
                     "always read.")


@app.command("ingest")
def ingest_command(
    paths: Annotated[list[Path], typer.Argument(help=INGEST_PATHS_HELP)],
    bridge_name: Annotated[str, typer.Option("--bridge", help="Bridge the recordings were made on.")],
    db: DbOption = None,
    activity: Annotated[str | None, typer.Option("--activity", help="standing, jumping, walking or deck (a sensor on the bridge: no added mass); default: from the file, else blind.")] = None,
    mass: Annotated[float | None, typer.Option("--pedestrian-mass", help="Pedestrian mass in kg.")] = None,
    workers: Annotated[int | None, typer.Option("--workers", help="Local worker processes.")] = None,
    scheduler: Annotated[str | None, typer.Option("--scheduler", help="Dask scheduler address (tcp://host:8786).")] = None,
    skip_bad: Annotated[bool, typer.Option("--skip-bad", help="Store the good files even if some cannot be read (files found in folders or zips that are plainly no recording are skipped anyway).")] = False,
    quick: Annotated[bool, typer.Option("--quick", help="Skip identification's random-response cluster fit and resonant-line fit (log-parabola peaks only; much faster).")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar, no per-file lines (the summary still counts skipped files and start times taken from file modification times).")] = False,
) -> None:
    """Read, identify and store recordings of a bridge (a file already stored is skipped).

    Each recording is identified as one voice of a crowd: a bridge mode needs 10 dB over the noise floor instead of the 12 dB of `pedsense identify`; the consensus outvotes the extra noise peaks.

    A file found by walking a folder or zip is skipped, with a line saying why, when it fails to read and is plainly no acceleration recording: text with no table of numbers (notes, a README), or a table whose values after the time column are only whole-number 0/1 flags or rising counts (a step counter's log), with no column named like an acceleration. Anything else that fails to read (a cut-off or damaged recording, a header with no rows) fails the ingest as before. A file named on the command line is always read.

    A recording with no clock of its own gets a file's time as start time: its file's modification time or, in a zip, its own time there (a zip export: its files' earliest), the exact UTC time of an extended-timestamp or NTFS extra field, else the member's DOS time, the archiving machine's local time with no time zone, taken as UTC; only a member with no time at all gets the archive's modification time (when the zip was made). Ingest says so per file and stores metadata start_time_source ("recording", "file modification time", "zip member modification time" or "zip member modification time (no time zone)"), and `bridge status` counts them, since day/week tracking depends on start times.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn

    from pedsense.cli import progress_bar
    from pedsense.crowd.aggregate import QUICK_IDENTIFY_OPTIONS
    from pedsense.crowd.pipeline import UnreadableFilesError, ingest_paths

    check_activity(activity)
    if mass is not None:
        check_range("--pedestrian-mass", mass, PEDESTRIAN_MASS_RANGE_KG, "kg")
    if workers is not None and scheduler is not None:
        raise InputError("give either --workers or --scheduler, not both")
    check_workers(workers)
    if scheduler is not None and importlib.util.find_spec("distributed") is None:
        raise InputError("--scheduler needs Dask distributed: pip install 'pedsense[dask]'")
    for p in paths:
        if not p.exists():
            raise InputError(f"{p}: no such file or folder")
    console = Console(stderr=True)
    with _open(db) as store:
        store.get_bridge(bridge_name)  # unknown bridge: fail before any work
        with progress_bar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                          TimeElapsedColumn(), console=console, disable=quiet,
                          transient=True) as prog:
            tasks: dict[str, int] = {}
            done = {"total": 0, "process": 0, "store": 0}

            parallel = (workers or 1) > 1 or scheduler is not None

            def progress(stage: str, n: int) -> None:
                done[stage] += n
                if stage == "total":
                    # worker processes take a few seconds to start (imports, compiled code)
                    # and report in chunks: say so while the bar still stands at 0
                    tasks["process"] = prog.add_task(
                        "identify (starting the workers)" if parallel and n > 1 else "identify",
                        total=n)
                    tasks["store"] = prog.add_task("store", total=n)
                else:
                    if stage == "process" and done["process"] == n:
                        prog.update(tasks["process"], description="identify")
                    prog.advance(tasks[stage], n)

            try:
                report = ingest_paths(store, bridge_name, [str(p) for p in paths],
                                      activity=activity.lower() if activity else None,
                                      pedestrian_mass_kg=mass, workers=workers,
                                      scheduler=scheduler, skip_bad=skip_bad, progress=progress,
                                      identify_options=dict(QUICK_IDENTIFY_OPTIONS) if quick
                                      else None)
            except UnreadableFilesError as exc:  # the library names its skip_bad=True
                raise InputError(f"{exc.summary} (use --skip-bad to store the rest)") from None
            except KeyboardInterrupt:
                prog.stop()
                typer.echo(_interrupted(done), err=True)
                raise
    if not quiet:
        n_said = n_known = 0
        for o in report.outcomes:
            if o.error is None and not o.created and o.skipped is None:
                n_known += 1  # already ingested: the first few by name, the rest counted
                if n_known <= MTIME_LINES:
                    typer.echo(o.message)
            elif o.error is None and not o.created:
                typer.echo(o.message)  # not a recording
            for note in o.notes if o.created else ():
                typer.echo(f"{o.name}: note: {note}")
            if o.created and o.start_time_from_mtime:
                n_said += 1
                if n_said <= MTIME_LINES:
                    typer.echo(f"{o.name}: start time {o.start_time} is "
                               f"{_FILE_TIME_WORDS.get(o.start_time_source or '', 'a file time')} "
                               "(the recording has no clock of its own)")
        if n_known > MTIME_LINES:
            typer.echo(f"... and {n_known - MTIME_LINES} more file(s) already ingested "
                       "(nothing to do)")
        if n_said > MTIME_LINES:
            typer.echo(f"... and {n_said - MTIME_LINES} more recording(s) whose start time is a "
                       "file's time (counted below; their times are in the store's metadata)")
    for o in report.failed:
        typer.echo(f"skipped: {o.error}", err=True)
    n_skip = len(report.skipped)
    typer.echo(f"{report.stored} stored, {report.duplicates} already ingested, "
               f"{len(report.failed)} failed"
               + (f", {n_skip} skipped (not recordings)" if n_skip else ""))
    n_mtime = len(report.stored_with_mtime_start)
    if n_mtime:
        n_zone = sum(1 for o in report.stored_with_mtime_start
                     if o.start_time_source == ZIP_MEMBER_LOCAL_SOURCE)
        typer.echo(f"note: {n_mtime} of the {report.stored} stored recording(s) have no clock of "
                   "their own: their start times are file modification times"
                   + _no_zone_note(n_zone)
                   + ", which day/week tracking (`bridge status`) takes as when they were recorded")


#: Recordings whose file-time start time ``ingest`` names one by one, and files found
#: already ingested it names (the rest of each are counted).
MTIME_LINES = 10


def _interrupted(done: dict[str, int]) -> str:
    """What an interrupted ingest (Ctrl-C, ``kill``) did, from its progress counts: the files
    are stored in chunks, each its own transaction, so a rerun skips the stored ones."""
    total, stored = done["total"], done["store"]
    if not total:
        return "interrupted while looking for recordings; nothing stored"
    if not stored:
        return (f"interrupted after identifying {done['process']} of {total} file(s); nothing "
                "stored: rerun the same command to ingest them")
    return (f"interrupted while storing: {stored} of {total} file(s) handled (stored or found "
            "stored already), the rest not: rerun the same command, which skips the stored ones")


#: what each stand-in start time is, in ingest's line per recording
_FILE_TIME_WORDS = {
    MTIME_SOURCE: "the file's modification time",
    ZIP_MEMBER_SOURCE: "a zip member's own modification time (UTC)",
    ZIP_MEMBER_LOCAL_SOURCE: "a zip member's own modification time, the archiving machine's "
                             "local time with no time zone, taken as UTC",
    INGEST_TIME_SOURCE: "the time it was ingested",
}
