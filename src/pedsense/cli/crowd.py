"""``pedsense bridge add/set/list/status`` and ``pedsense ingest``: the crowdsensing commands.

Thin: parse, call :mod:`pedsense.store` / :mod:`pedsense.crowd`, print.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import PedsenseTyper, app, check_activity, check_plot_path, check_workers
from pedsense.crowd.start_times import (
    INGEST_TIME_SOURCE,
    MTIME_SOURCE,
    ZIP_MEMBER_LOCAL_SOURCE,
    ZIP_MEMBER_SOURCE,
)
from pedsense.errors import InputError
from pedsense.model.limits import PEDESTRIAN_MASS_RANGE_KG, check_range

bridge = PedsenseTyper(help="Monitored bridges: add, set, list, status.", no_args_is_help=True)
app.add_typer(bridge, name="bridge")

DbOption = Annotated[
    str | None,
    typer.Option("--db", help="Database URL (default: $PEDSENSE_DB_URL or a SQLite file in the data folder)."),
]


INGEST_PATHS_HELP = ("Recording files, folders or zips. An app export (a phyphox or Sensor Logger "
                     "folder or zip, also one unzipped inside a folder, one zipped with its "
                     "folder, one of several export folders in a zip) is one recording. A zip "
                     "whose files all sit under one folder is read as that folder; macOS "
                     "__MACOSX/, ._* and .DS_Store members are ignored. Files "
                     "found inside a folder or zip that are plainly no recording (notes, a step "
                     "counter's log) are skipped with a line saying why; a file named here is "
                     "always read.")

MASS_HELP = ("Deck mass per length in kg/m, if known (drawings). The consensus then takes the "
             "modal mass as m L / 2 (a uniform simply supported span) and derives each "
             "pedestrian's added-mass shift from it: more accurate than blind.")


def _open(db: str | None, *, create: bool = False):  # noqa: ANN202 - returns a pedsense.store.Store
    """The store at ``db``; only ``bridge add`` creates a SQLite file (a mistyped path for any
    other command is an error, not a new empty database)."""
    from pedsense.store import Store, StoreNotFoundError
    from pedsense.store.engine import parse_url, sqlite_path

    url = parse_url(db)
    if url.get_backend_name() == "sqlite" and sqlite_path(url) is None:
        raise InputError(f"--db {db} is an in-memory database, which keeps nothing "
                         "after the command ends; give a file, e.g. sqlite:///pedsense.db")
    try:
        return Store(db, create=create)
    except StoreNotFoundError as exc:
        where = f" --db {db}" if db is not None else ""
        raise StoreNotFoundError(f"{exc}; `pedsense bridge add NAME --span M{where}` creates it",
                                 default_location=exc.default_location) from None


@bridge.command("add")
def bridge_add(
    name: Annotated[str, typer.Argument(help="Unique bridge name.")],
    span: Annotated[float, typer.Option("--span", help="Main span in metres.")],
    db: DbOption = None,
    notes: Annotated[str, typer.Option("--notes", help="Free text.")] = "",
    mass: Annotated[float | None, typer.Option("--mass-per-length", help=MASS_HELP)] = None,
) -> None:
    """Add a bridge to the monitoring database (creating a SQLite database file if needed)."""
    from pedsense.store.store import check_bridge_fields, check_mass_per_length

    check_bridge_fields(name, span, notes)  # bad arguments must not leave a new database behind
    check_mass_per_length(mass)
    with _open(db, create=True) as store:
        b = store.add_bridge(name, span_m=span, notes=notes, mass_per_length_kgm=mass)
    mass_text = _mass_text(b)
    typer.echo(f"added bridge {b.name!r} (span {b.span_m:g} m{', ' + mass_text if mass_text else ''})")


def _mass_text(b) -> str:  # noqa: ANN001 - a pedsense.store.Bridge
    """``"224 kg/m, modal mass 3696 kg"``, or ``""`` when the mass per length is unknown."""
    if b.mass_per_length_kgm is None:
        return ""
    return f"{b.mass_per_length_kgm:g} kg/m, modal mass {b.modal_mass_kg:.6g} kg"


@bridge.command("set")
def bridge_set(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    mass: Annotated[float | None, typer.Option("--mass-per-length", help=MASS_HELP)] = None,
    unknown_mass: Annotated[bool, typer.Option(
        "--unknown-mass", help="Forget a stored mass per length (back to the blind consensus).")] = False,
    db: DbOption = None,
) -> None:
    """Set or forget a bridge's deck mass per length."""
    if (mass is None) == (not unknown_mass):
        raise InputError("give exactly one of --mass-per-length KG/M and --unknown-mass")
    from pedsense.store.store import check_mass_per_length

    check_mass_per_length(mass)
    with _open(db) as store:
        b = store.set_bridge_mass(name, mass)
    typer.echo(f"bridge {b.name!r}: mass per length {_mass_text(b) or 'unknown'}")


@bridge.command("list")
def bridge_list(
    db: DbOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="JSON output.")] = False,
) -> None:
    """List the bridges and how many recordings each has."""
    from pedsense.store import StoreNotFoundError

    try:
        with _open(db) as store:
            rows = [(b, store.recording_count(b.name)) for b in store.list_bridges()]
    except StoreNotFoundError as exc:
        if not exc.default_location:
            raise  # a --db (or $PEDSENSE_DB_URL) naming no database: likely a typo
        rows = []  # nothing stored on this machine yet
    if as_json:
        typer.echo(json.dumps([{"name": b.name, "span_m": b.span_m,
                                "mass_per_length_kgm": b.mass_per_length_kgm, "notes": b.notes,
                                "recordings": n, "created_at": b.created_at.isoformat()}
                               for b, n in rows], indent=2))
        return
    if not rows:
        typer.echo("no bridges yet; add one with: pedsense bridge add NAME --span M")
        return
    for b, n in rows:
        mass = "mass unknown" if b.mass_per_length_kgm is None else f"{b.mass_per_length_kgm:g} kg/m"
        typer.echo(f"{b.name}\tspan {b.span_m:g} m\t{mass}\t{n} recording(s)"
                   + (f"\t{b.notes}" if b.notes else ""))


@bridge.command("status")
def bridge_status_command(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    db: DbOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="JSON output.")] = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the frequency history as an image (.png, .pdf, .svg, .jpg or .jpeg).")] = None,
    window: Annotated[str, typer.Option("--window", help="Tracking window: day, week or a number of days.")] = "week",
    baseline_windows: Annotated[int | None, typer.Option("--baseline-windows", help="Leading windows forming the baseline (default 4, or all but the last when 4 or fewer windows have data).")] = None,
    k_sigma: Annotated[float, typer.Option("--k-sigma", help="Flag when a shift exceeds k sigma ...")] = 3.0,
    threshold: Annotated[float, typer.Option("--threshold-pct", help="... and this many percent.")] = 0.5,
    min_window: Annotated[int, typer.Option("--min-window-recordings", help="Windows with fewer recordings are listed but not compared with the baseline.")] = 5,
    save: Annotated[bool, typer.Option("--save", help="Store the per-window consensus in the history tables.")] = False,
    estimator: Annotated[str, typer.Option(
        "--estimator",
        help="one-sided (default: records declared standing/jumping, or without a declared "
             "activity and a gait comb, are people whose mass lowers the bridge), trimmed-mean "
             "or median (every recording free of added mass, or already corrected). Records "
             "ingested with --activity deck are read unbiased by all three.")] = "one-sided",
    ignore_mass: Annotated[bool, typer.Option(
        "--ignore-mass", help="Blind consensus even where the bridge's mass per length is stored.")] = False,
) -> None:
    """Consensus modes of a bridge, their history per window and change flags.

    Also says how many recordings have a file's time for a start time (no clock of their own: a file's modification time, or a zip member's own time; JSON: start_times_from_file_mtime, start_time_sources) and how many of those are zip members' times with no time zone: their day/week windows are only as right as those times.
    """
    from pedsense.crowd.status import bridge_status, plot_history, save_tracking
    from pedsense.crowd.tracking import parse_scheme

    parse_scheme(window)
    from pedsense.crowd.aggregate import ESTIMATORS

    if estimator not in ESTIMATORS:
        raise InputError(f"--estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    if plot is not None:
        check_plot_path(plot)
    if baseline_windows is not None and baseline_windows < 1:
        raise InputError("--baseline-windows must be at least 1")
    if min_window < 1:
        raise InputError(f"--min-window-recordings must be at least 1, got {min_window}")
    with _open(db) as store:
        status, tracking = bridge_status(store, name, scheme=window, baseline=baseline_windows,
                                         k_sigma=k_sigma, threshold_pct=threshold,
                                         min_window_recordings=min_window,
                                         estimator=estimator,
                                         **({"modal_mass_kg": None} if ignore_mass else {}))
        # the plot first: a plot that cannot be written must not leave saved windows behind
        if plot is not None:
            if tracking is None:
                raise InputError(f"bridge {status['bridge']!r} has no recordings to plot")
            plot_history(tracking, plot,
                         title=f"{status['bridge']}: consensus per {tracking.scheme}")
        if save and tracking is not None:
            status["saved_windows"] = save_tracking(store, status["bridge"], tracking)
    if as_json:
        typer.echo(json.dumps(status, indent=2))
        return
    mm = status["modal_mass_kg"]
    typer.echo(f"{status['bridge']}: {status['recordings']} recording(s), span {status['span_m']:g} m"
               + (f", modal mass {mm:.6g} kg" if mm is not None else ""))
    n_mtime = status["start_times_from_file_mtime"]
    if n_mtime:
        typer.echo(f"  start times: {n_mtime} of {status['recordings']} recording(s) have no clock "
                   "of their own; their start times are file modification times"
                   + _no_zone_note(status["start_time_sources"].get(ZIP_MEMBER_LOCAL_SOURCE, 0))
                   + ", so their day/week windows may be wrong")
    if not status["modes"]:
        typer.echo("  no consensus modes yet")
    for i, m in enumerate(status["modes"], 1):
        lo, hi = m["ci_hz"]
        typer.echo(f"  mode {i}: {m['frequency_hz']:.4f} Hz  (95 % CI {lo:.4f}-{hi:.4f}, "
                   f"spread {m['spread_hz']:.4f} Hz, {m['support']} recordings)")
    if status["windows"]:
        typer.echo(f"  {len(status['windows'])} {status.get('scheme', window)} window(s) tracked")
    for f in status["flags"]:
        typer.echo(f"  FLAG: {f['message']}")
    if status["flags"]:
        typer.echo("  (the modes listed above pool every recording, before and after a shift: a "
                   "shifted mode can show twice)")
    if status["windows"] and status["baseline"] and status["baseline"]["modes"]:
        typer.echo(f"  {_comparison_summary(status, min_window)}")
    if plot is not None:
        typer.echo(f"  history plot: {plot}")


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
    from pedsense.crowd.pipeline import ingest_paths

    check_activity(activity)
    if mass is not None:
        check_range("--pedestrian-mass", mass, PEDESTRIAN_MASS_RANGE_KG, "kg")
    if workers is not None and scheduler is not None:
        raise InputError("give either --workers or --scheduler, not both")
    check_workers(workers)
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

            def progress(stage: str, n: int) -> None:
                if stage == "total":
                    tasks["process"] = prog.add_task("identify", total=n)
                    tasks["store"] = prog.add_task("store", total=n)
                else:
                    prog.advance(tasks[stage], n)

            report = ingest_paths(store, bridge_name, [str(p) for p in paths],
                                  activity=activity.lower() if activity else None,
                                  pedestrian_mass_kg=mass, workers=workers, scheduler=scheduler,
                                  skip_bad=skip_bad, progress=progress,
                                  identify_options=dict(QUICK_IDENTIFY_OPTIONS) if quick else None)
    if not quiet:
        for o in report.outcomes:
            if o.error is None and not o.created:
                typer.echo(o.message)  # already ingested, or not a recording
            for note in o.notes if o.created else ():
                typer.echo(f"{o.name}: note: {note}")
            if o.created and o.start_time_from_mtime:
                typer.echo(f"{o.name}: start time {o.start_time} is "
                           f"{_FILE_TIME_WORDS.get(o.start_time_source or '', 'a file time')} "
                           "(the recording has no clock of its own)")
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


def _comparison_summary(status: dict, min_window: int) -> str:
    """One line on what the windows after the baseline were compared with: flags, modes not
    found, windows with too few recordings (``status`` as :func:`bridge_status` gives it)."""
    after = [w for w in status["windows"] if not w["in_baseline"]]
    if not after:
        return (f"no flags: no window after the baseline yet (all {len(status['windows'])} "
                "window(s) form it)")
    few = sum(1 for w in after if any(c["status"] == "too few recordings" for c in w["comparisons"]))
    lost = sum(1 for w in after for c in w["comparisons"] if c["status"] == "not found")
    head = (f"{len(status['flags'])} flag(s)" if status["flags"] else
            "no flags: every mode within its baseline band" if not (few or lost) else
            "no flags where compared")
    parts = [head + f" in {len(after)} window(s) after the baseline"]
    if few:
        parts.append(f"{few} of them not compared (fewer than {min_window} recordings; "
                     "--min-window-recordings)")
    if lost:
        from pedsense.crowd.tracking import MATCH_REL

        parts.append(f"{lost} time(s) a baseline mode was not found (no consensus mode within "
                     f"{100 * MATCH_REL:g} %)")
    return "; ".join(parts)


#: what each stand-in start time is, in ingest's line per recording
_FILE_TIME_WORDS = {
    MTIME_SOURCE: "the file's modification time",
    ZIP_MEMBER_SOURCE: "a zip member's own modification time (UTC)",
    ZIP_MEMBER_LOCAL_SOURCE: "a zip member's own modification time, the archiving machine's "
                             "local time with no time zone, taken as UTC",
    INGEST_TIME_SOURCE: "the time it was ingested",
}


def _no_zone_note(n: int) -> str:
    if not n:
        return ""
    return (f" ({n} of them zip members' times with no time zone, taken as UTC: off by the "
            "archiving machine's UTC offset)")
