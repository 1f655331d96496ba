"""``pedsense bridge add/set/remove/list/status/recordings/remove-recordings`` and ``pedsense ingest``: the crowdsensing commands.

Thin: parse, call :mod:`pedsense.store` / :mod:`pedsense.crowd`, print.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import (
    PedsenseTyper,
    app,
    check_activity,
    check_plot_path,
    check_workers,
    json_text,
)
from pedsense.crowd.start_times import (
    INGEST_TIME_SOURCE,
    MTIME_SOURCE,
    ZIP_MEMBER_LOCAL_SOURCE,
    ZIP_MEMBER_SOURCE,
)
from pedsense.errors import InputError
from pedsense.model.limits import PEDESTRIAN_MASS_RANGE_KG, check_range

bridge = PedsenseTyper(help="Monitored bridges: add, set, remove, list, status, recordings, remove-recordings.", no_args_is_help=True)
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

#: Windows the status table lists without --all-windows (the latest ones).
TABLE_ROWS = 8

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
    span: Annotated[float | None, typer.Option(
        "--span", help="Main span in metres (recordings ingested from now on are identified "
                       "with it; stored ones keep their peaks).")] = None,
    notes: Annotated[str | None, typer.Option("--notes", help="Free text (replaces the notes).")] = None,
    rename: Annotated[str | None, typer.Option("--rename", help="New name for the bridge.")] = None,
    db: DbOption = None,
) -> None:
    """Change a bridge's deck mass per length, span, notes or name (one transaction)."""
    from pedsense.store.store import (
        check_bridge_name,
        check_bridge_notes,
        check_bridge_span,
        check_mass_per_length,
    )

    if mass is not None and unknown_mass:
        raise InputError("give either --mass-per-length KG/M or --unknown-mass, not both")
    if mass is None and not unknown_mass and span is None and notes is None and rename is None:
        raise InputError("nothing to change: give --mass-per-length, --unknown-mass, --span, "
                         "--notes or --rename")
    check_mass_per_length(mass)
    for value, check in ((span, check_bridge_span), (notes, check_bridge_notes),
                         (rename, check_bridge_name)):
        if value is not None:
            check(value)
    with _open(db) as store:
        before = store.get_bridge(name)
        b = store.update_bridge(
            before.name, new_name=rename, span_m=span, notes=notes,
            **({"mass_per_length_kgm": None if unknown_mass else mass}
               if mass is not None or unknown_mass else {}))
        n = store.recording_count(b.name) if span is not None else 0
    if rename is not None:
        typer.echo(f"bridge {before.name!r} is now {b.name!r}")
    if span is not None:
        typer.echo(f"bridge {b.name!r}: span {b.span_m:g} m (was {before.span_m:g} m)")
        if n and b.span_m != before.span_m:
            typer.echo(f"note: its {n} stored recording(s) were identified with the span "
                       f"{before.span_m:g} m and keep those peaks; recordings ingested from now "
                       "on use the new span")
    if notes is not None:
        typer.echo(f"bridge {b.name!r}: notes {b.notes!r}")
    if mass is not None or unknown_mass:
        typer.echo(f"bridge {b.name!r}: mass per length {_mass_text(b) or 'unknown'}")


@bridge.command("remove")
def bridge_remove(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    with_recordings: Annotated[bool, typer.Option(
        "--with-recordings", help="Remove its recordings too (else a bridge with recordings is "
                                  "left as it is).")] = False,
    db: DbOption = None,
) -> None:
    """Remove a bridge from the monitoring database (one transaction).

    A bridge with recordings is removed only with --with-recordings; their peaks and the bridge's saved consensus windows go too. The raw files stay in the store's raw folder.
    """
    with _open(db) as store:
        b = store.get_bridge(name)
        n = store.remove_bridge(b.name, with_recordings=with_recordings)
    typer.echo(f"removed bridge {b.name!r}" + (f" and its {n} recording(s)" if n else ""))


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


@bridge.command("recordings")
def bridge_recordings(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    db: DbOption = None,
    since: Annotated[str | None, typer.Option(
        "--since", help="Only recordings from this time (ISO 8601 date or time, UTC unless it "
                        "says).")] = None,
    until: Annotated[str | None, typer.Option(
        "--until", help="Only recordings before this time (as --since).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="JSON output.")] = False,
) -> None:
    """List a bridge's recordings by start time: id, start time (UTC), duration, activity, format, the frequencies identification found, and the file each came from."""
    t_since = _parse_time("--since", since)
    t_until = _parse_time("--until", until)
    with _open(db) as store:
        b = store.get_bridge(name)
        recs = store.recordings(b.name, since=t_since, until=t_until)
    if as_json:
        typer.echo(json_text([_recording_json(r) for r in recs]))
        return
    if not recs:
        when = " in that time" if since or until else ""
        typer.echo(f"bridge {b.name!r} has no recordings{when}")
        return
    typer.echo(f"{'id':>6}  {'start (UTC)':<16}  {'duration':>8}  {'activity':<8}  "
               f"{'format':<16}  {'identified (Hz)':<26}  file")
    for r in recs:
        typer.echo(f"{r.id:>6}  {r.start_time:%Y-%m-%d %H:%M}  {r.duration_s:>6.1f} s  "
                   f"{r.activity:<8}  {r.format:<16}  {_identified_text(r):<26}  "
                   f"{r.source_name or '-'}")
    typer.echo(f"{len(recs)} recording(s)")


def _identified_text(r) -> str:  # noqa: ANN001 - a pedsense.store.StoredRecording
    """The first three frequencies identification found in a stored recording, or ``-``."""
    fs = r.metadata.get("identified_frequencies_hz") or []
    text = ", ".join(f"{f:.3f}" for f in fs[:3] if isinstance(f, int | float))
    return (text + (", ..." if len(fs) > 3 else "")) or "-"


def _recording_json(r) -> dict:  # noqa: ANN001 - a pedsense.store.StoredRecording
    return {"id": r.id, "start_time": r.start_time.isoformat(), "duration_s": r.duration_s,
            "sample_rate_hz": r.sample_rate_hz, "activity": r.activity, "format": r.format,
            "device": r.device, "pedestrian_mass_kg": r.pedestrian_mass_kg,
            "source_name": r.source_name, "sha256": r.sha256,
            "ingested_at": r.ingested_at.isoformat(),
            "identified_frequencies_hz": r.metadata.get("identified_frequencies_hz"),
            "start_time_source": r.metadata.get("start_time_source")}


#: Removed recordings ``bridge remove-recordings`` names one by one (the rest are counted).
REMOVED_LINES = 20
#: The most ids one ``a-b`` range of ``bridge remove-recordings`` may span.
MAX_RANGE = 1_000_000


def parse_recording_ids(items: list[str]) -> list[int]:
    """Recording ids from ``12``, ``12-40`` (inclusive) and comma-separated lists of them."""
    ids: list[int] = []
    for item in items:
        for part in item.split(","):
            text = part.strip()
            lo, dash, hi = text.partition("-")
            try:
                a = int(lo)
                b = int(hi) if dash else a
            except ValueError:
                raise InputError(f"not a recording id or range: {part!r} (give ids like 12, "
                                 "ranges like 12-40, or --files PATH... for the recordings "
                                 "ingested from those files)") from None
            if a < 1 or b < a or b - a >= MAX_RANGE:
                raise InputError(f"not a recording range: {part!r} (ids start at 1, a range "
                                 f"runs upwards and spans at most {MAX_RANGE:,} ids)")
            ids.extend(range(a, b + 1))
    return ids


@bridge.command("remove-recordings")
def bridge_remove_recordings(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    items: Annotated[list[str], typer.Argument(
        help="Recording ids (12), ranges (12-40) or lists (12,15), as `ingest` and `bridge "
             "recordings` print them; with --files, the files, folders or zips ingested.")],
    files: Annotated[bool, typer.Option(
        "--files", help="The arguments are files, folders or zips: remove the recordings "
                        "stored from them (found by their bytes, as ingest does).")] = False,
    dry_run: Annotated[bool, typer.Option(
        "--dry-run", help="Say what would be removed; remove nothing.")] = False,
    db: DbOption = None,
) -> None:
    """Remove recordings from a bridge, e.g. ones ingested into the wrong bridge.

    One transaction: every id must be a recording of this bridge, or nothing is removed. Their peaks go with them, and so do saved consensus windows (`bridge status --save`) whose time span holds a removed recording (they were computed with it). The raw files stay in the store's raw folder. To move recordings to the right bridge, ingest the same files there and remove them here.
    """
    from pedsense.crowd.pipeline import stored_recordings_of_files

    not_stored: list[str] = []
    with _open(db) as store:
        b = store.get_bridge(name)
        if files:
            found = stored_recordings_of_files(store, b.name, items)
            not_stored = [n for n, rid in found if rid is None]
            ids = [rid for _, rid in found if rid is not None]
            if not ids:
                raise InputError(f"none of the {len(found)} recording file(s) found is stored "
                                 f"for bridge {b.name!r} (by its bytes); nothing removed")
        else:
            ids = parse_recording_ids(items)
        res = store.remove_recordings(b.name, ids, dry_run=dry_run)
        left = store.recording_count(b.name)
    for name_ in not_stored[:REMOVED_LINES]:
        typer.echo(f"{name_}: not stored for bridge {b.name!r} (by its bytes); left alone")
    if len(not_stored) > REMOVED_LINES:
        typer.echo(f"... and {len(not_stored) - REMOVED_LINES} more file(s) not stored")
    verb = "would remove" if dry_run else "removed"
    for r in res.recordings[:REMOVED_LINES]:
        typer.echo(f"{verb} recording {r.id}: {r.start_time:%Y-%m-%d %H:%M} UTC, "
                   f"{r.activity}, {r.source_name or '-'}")
    if len(res.recordings) > REMOVED_LINES:
        typer.echo(f"... and {len(res.recordings) - REMOVED_LINES} more")
    windows = (f" and {res.consensus_windows} saved consensus window(s) computed with them"
               if res.consensus_windows else "")
    typer.echo(f"{verb} {len(res.recordings)} recording(s) of bridge {b.name!r}{windows}"
               + ("; nothing removed (--dry-run)" if dry_run else
                  f"; {left} left"))


@bridge.command("status")
def bridge_status_command(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    db: DbOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="JSON output.")] = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the frequency history as an image (.png, .pdf, .svg, .jpg or .jpeg).")] = None,
    csv_out: Annotated[Path | None, typer.Option("--csv", help="Write the history as a CSV table: one row per window and baseline mode (frequency, shift, band, flagged, support, status).")] = None,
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
    since: Annotated[str | None, typer.Option(
        "--since", help="Only the recordings and windows from this time (ISO 8601 date or "
                        "time, UTC unless it says: 2026-07-01, 2026-07-01T12:00+02:00); the "
                        "windows are still compared with the bridge's baseline (its first "
                        "windows, or --baseline-windows).")] = None,
    until: Annotated[str | None, typer.Option(
        "--until", help="Only the recordings and windows before this time (as --since).")] = None,
    all_windows: Annotated[bool, typer.Option(
        "--all-windows", help=f"List every window in the table, not only the last {TABLE_ROWS}.")] = False,
) -> None:
    """Consensus modes of a bridge, their history per window and change flags.

    Also says how many recordings have a file's time for a start time (no clock of their own: a file's modification time, or a zip member's own time; JSON: start_times_from_file_mtime, start_time_sources) and how many of those are zip members' times with no time zone: their day/week windows are only as right as those times.
    """
    from pedsense.crowd.status import bridge_status, history_figure, save_tracking
    from pedsense.crowd.tracking import parse_scheme

    parse_scheme(window)
    from pedsense.crowd.aggregate import ESTIMATORS

    if estimator not in ESTIMATORS:
        raise InputError(f"--estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    if plot is not None:
        check_plot_path(plot)
    if csv_out is not None:
        from pedsense.cli._files import check_output_file

        check_output_file("--csv", csv_out)
    if baseline_windows is not None and baseline_windows < 1:
        raise InputError("--baseline-windows must be at least 1")
    if min_window < 1:
        raise InputError(f"--min-window-recordings must be at least 1, got {min_window}")
    t_since = _parse_time("--since", since)
    t_until = _parse_time("--until", until)
    if t_since is not None and t_until is not None and t_until <= t_since:
        raise InputError(f"--until ({until}) must be after --since ({since})")
    with _open(db) as store:
        status, tracking = bridge_status(store, name, scheme=window, baseline=baseline_windows,
                                         k_sigma=k_sigma, threshold_pct=threshold,
                                         min_window_recordings=min_window,
                                         estimator=estimator, since=t_since, until=t_until,
                                         baseline_from_all=True,
                                         **({"modal_mass_kg": None} if ignore_mass else {}))
        # the plot first: a plot that cannot be written must not leave saved windows behind
        if plot is not None:
            if tracking is None:
                raise InputError(f"bridge {status['bridge']!r} has no recordings to plot")
            from pedsense.cli._files import write_figure

            write_figure(history_figure(
                tracking, title=f"{status['bridge']}: consensus per {_scheme_words(status)} window"),
                plot, dpi=110)
        if csv_out is not None:
            if tracking is None:
                raise InputError(f"bridge {status['bridge']!r} has no recordings to tabulate")
            _write_history_csv(tracking, csv_out)
        if save and tracking is not None:
            status["saved_windows"] = save_tracking(store, status["bridge"], tracking)
            status["unchanged_windows"] = len(tracking.windows) - status["saved_windows"]
    if as_json:
        typer.echo(json_text(status))
        return
    for line in status_lines(status, min_window, since=since, until=until,
                             table_rows=None if all_windows else TABLE_ROWS):
        typer.echo(line)
    if plot is not None:
        typer.echo(f"  history plot: {plot}")
    if csv_out is not None:
        typer.echo(f"  history table: {csv_out}")
    if "saved_windows" in status:
        same = status["unchanged_windows"]
        typer.echo(f"  saved {status['saved_windows']} window(s) to the store's history tables"
                   + (f" ({same} unchanged since they were last saved, not saved again)"
                      if same else ""))


def _write_history_csv(tracking, out: Path) -> None:  # noqa: ANN001 - a crowd Tracking
    """``bridge status --csv``: :func:`pedsense.crowd.status.history_rows`, whole or not at all."""
    import csv

    from pedsense.cli._files import write_staged
    from pedsense.crowd.status import HISTORY_COLUMNS, history_rows

    rows = history_rows(tracking)

    def write(stage: Path) -> list[Path]:
        with open(stage / out.name, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=HISTORY_COLUMNS)
            w.writeheader()
            w.writerows({k: "" if v is None else v for k, v in r.items()} for r in rows)
        return [stage / out.name]

    write_staged([("--csv", out.parent, write)])


def _parse_time(option: str, text: str | None):  # noqa: ANN202 - datetime | None
    """``--since``/``--until``: an ISO 8601 date or time, UTC unless it names a zone."""
    from datetime import UTC, datetime

    if text is None:
        return None
    try:
        t = datetime.fromisoformat(text.strip())
    except ValueError:
        raise InputError(f"{option} must be an ISO 8601 date or time (2026-07-01, "
                         f"2026-07-01T12:00, 2026-07-01T12:00+02:00), got {text!r}") from None
    return t.replace(tzinfo=UTC) if t.tzinfo is None else t.astimezone(UTC)


def status_lines(status: dict, min_window: int = 5, *, since: str | None = None,
                 until: str | None = None, table_rows: int | None = TABLE_ROWS) -> list[str]:
    """What ``pedsense bridge status`` prints, from the dict :func:`bridge_status` gives: the
    bridge, the pooled modes, the baseline, one summary per flagged mode (its first and latest
    flag), what was compared and a table of the latest ``table_rows`` windows (all: ``None``)."""
    mm = status["modal_mass_kg"]
    period = "".join([f" since {since}" if since else "", f" until {until}" if until else ""])
    out = [f"{status['bridge']}: {status['recordings']} recording(s){period}, span "
           f"{status['span_m']:g} m" + (f", modal mass {mm:.6g} kg" if mm is not None else "")]
    n_mtime = status["start_times_from_file_mtime"]
    if n_mtime:
        out.append(f"  start times: {n_mtime} of {status['recordings']} recording(s) have no clock "
                   "of their own; their start times are file modification times"
                   + _no_zone_note(status["start_time_sources"].get(ZIP_MEMBER_LOCAL_SOURCE, 0))
                   + ", so their day/week windows may be wrong")
    if not status["modes"]:
        out.append("  no consensus modes yet")
    elif status["windows"]:
        out.append(f"  all {status['recordings']} recordings pooled (before and after any shift, "
                   "so a shifted mode can show twice):")
    for i, m in enumerate(status["modes"], 1):
        lo, hi = m["ci_hz"]
        out.append(f"  mode {i}: {m['frequency_hz']:.4f} Hz  (95 % CI {lo:.4f}-{hi:.4f}, "
                   f"spread {m['spread_hz']:.4f} Hz, {m['support']} recordings)")
    windows = status["windows"]
    if not windows:
        return out
    out.append(f"  {len(windows)} {_scheme_words(status)} window(s) tracked")
    base = status["baseline"] or {}
    base_modes = base.get("modes") or []
    in_base = [w for w in windows if w["in_baseline"]]
    if base.get("window"):
        what = (f"{len(in_base)} window(s)" if in_base else
                "the windows (before those shown)")
        out.append(f"  baseline: {what} from {base['window']['start'][:10]} up "
                   f"to {base['window']['end'][:10]}, {base.get('n_recordings', 0)} recordings")
        out.append("  baseline modes (the flags and the table count these): "
                   + (", ".join(f"mode {j} {m['frequency_hz']:.4f} Hz"
                                for j, m in enumerate(base_modes, 1)) or "none"))
    for j in range(len(base_modes)):
        out += _flag_summary(status, j)
    if base_modes:
        out.append(f"  {_comparison_summary(status, min_window)}")
        hint = _window_hint(status, min_window)
        if hint:
            out.append(f"  {hint}")
        out += _window_table(status, table_rows)
    return out


def _scheme_words(status: dict) -> str:
    """``"week"``, ``"day"`` or, for a custom window, its length (``"14-day"``, ``"6-hour"``)."""
    from datetime import datetime

    scheme = status.get("scheme", "")
    if scheme in ("day", "week") or not status["windows"]:
        return scheme
    w = status["windows"][0]
    days = (datetime.fromisoformat(w["end"]) - datetime.fromisoformat(w["start"])).total_seconds() / 86400
    return f"{days:g}-day" if days >= 1 else f"{24 * days:.3g}-hour"


def _flag_summary(status: dict, j: int) -> list[str]:
    """The flags of baseline mode ``j`` (0-based) in a few lines: in how many of the windows
    compared since the first flag it was out of its band, whether it still is, the shifts,
    and the first and latest flag's full message."""
    flags = [f for f in status["flags"] if f["mode"] == j + 1]
    if not flags:
        return []
    first, last = flags[0], flags[-1]
    compared = [w for w in status["windows"]
                if not w["in_baseline"] and w["comparisons"][j]["status"] == "compared"
                and w["start"] >= first["window"]["start"]]
    run = 0
    for w in reversed(compared):
        if not w["comparisons"][j]["flagged"]:
            break
        run += 1
    shifts = sorted((f["shift_pct"] for f in flags), key=abs)
    f0 = flags[0]["baseline_hz"]
    since = first["window"]["start"][:10]
    if run:
        now = f"out of it in the latest {run} compared in a row" if run > 1 else \
              "out of it in the latest compared"
    else:
        now = f"back within it in the latest compared ({compared[-1]['start'][:10]})"
    span = (f"shift {shifts[0]:+.2f} %" if len(shifts) == 1 else
            f"shifts {shifts[0]:+.2f} to {shifts[-1]:+.2f} %")
    if len(compared) == 1:
        head = f"left its band in the latest window compared ({since}); {span}"
    else:
        head = (f"left its band in {len(flags)} of the {len(compared)} windows compared since "
                f"{since}; {now}; {span}")
    lines = [f"  FLAG: mode {j + 1} (baseline {f0:.4f} Hz) {head}",
             f"    first:  {first['message']}"]
    if last is not first:
        lines.append(f"    latest: {last['message']}")
    return lines


def _window_hint(status: dict, min_window: int) -> str:
    """A longer window to suggest when most windows after the baseline have fewer than
    ``min_window`` recordings: the shortest whole number of weeks in which this bridge's rate
    of recordings gives about twice that many (so that few windows fall short by chance)."""
    import math
    from datetime import datetime

    after = [w for w in status["windows"] if not w["in_baseline"]]
    few = [w for w in after if w["n_recordings"] < min_window]
    if not after or 2 * len(few) < len(after):
        return ""
    start = datetime.fromisoformat(status["windows"][0]["start"])
    end = datetime.fromisoformat(status["windows"][-1]["end"])
    days = (end - start).total_seconds() / 86400.0
    length = (datetime.fromisoformat(after[0]["end"])
              - datetime.fromisoformat(after[0]["start"])).total_seconds() / 86400.0
    rate = sum(w["n_recordings"] for w in status["windows"]) / days
    weeks = math.ceil(2 * min_window / rate / 7.0)
    head = (f"{len(few)} of the {len(after)} windows after the baseline have fewer than "
            f"{min_window} recordings")
    if 7 * weeks <= length:
        return ""
    if 7 * weeks > days / 2:
        return (f"{head}; at this bridge's {rate:.2g} recordings a day a window needs about "
                f"{7 * weeks} days: wait for more history")
    return (f"{head}: at this bridge's {rate:.2g} recordings a day, --window {7 * weeks} gives "
            f"about {rate * 7 * weeks:.0f} a window")


def _window_table(status: dict, rows: int | None) -> list[str]:
    """The windows as a table, one row each: start, recordings, and per baseline mode the
    window's frequency and shift, ``FLAG`` where it left its band (``base`` marks the baseline
    windows); the latest ``rows`` windows (all when ``None``)."""
    windows = status["windows"]
    base_modes = status["baseline"]["modes"]
    shown = windows if rows is None or len(windows) <= rows else windows[-rows:]
    if rows is not None and len(shown) < len(windows):
        head = (f"  the latest {len(shown)} of {len(windows)} windows (--all-windows lists "
                "every one; --json and --plot have them all):")
    else:
        head = f"  the {len(windows)} window(s):"
    cell = 24
    lines = [head, "    " + "window from".ljust(17) + "recs".rjust(5) + "  "
             + "".join(f"mode {j} ({m['frequency_hz']:.4f} Hz)".ljust(cell)
                       for j, m in enumerate(base_modes, 1)).rstrip()]
    hourly = any(not w["start"].endswith("T00:00:00+00:00") for w in windows)
    for w in shown:
        when = w["start"][:16].replace("T", " ") if hourly else w["start"][:10]
        cells = []
        for c in w["comparisons"]:
            if c["status"] == "too few recordings":
                cells.append("too few")
            elif c["status"] == "not found":
                cells.append("not found")
            else:
                mark = " FLAG" if c["flagged"] else ""
                cells.append(f"{c['frequency_hz']:.4f} {c['shift_pct']:+.2f} %{mark}")
        if cells and all(x == "too few" for x in cells):
            body = "too few recordings to compare"
        else:
            body = "".join(x.ljust(cell) for x in cells).rstrip()
        tag = "  base" if w["in_baseline"] else ""
        lines.append("    " + when.ljust(17) + str(w["n_recordings"]).rjust(5) + "  " + body + tag)
    return lines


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
            done = {"total": 0, "process": 0, "store": 0}

            def progress(stage: str, n: int) -> None:
                done[stage] += n
                if stage == "total":
                    tasks["process"] = prog.add_task("identify", total=n)
                    tasks["store"] = prog.add_task("store", total=n)
                else:
                    prog.advance(tasks[stage], n)

            try:
                report = ingest_paths(store, bridge_name, [str(p) for p in paths],
                                      activity=activity.lower() if activity else None,
                                      pedestrian_mass_kg=mass, workers=workers,
                                      scheduler=scheduler, skip_bad=skip_bad, progress=progress,
                                      identify_options=dict(QUICK_IDENTIFY_OPTIONS) if quick
                                      else None)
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
