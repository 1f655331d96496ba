"""``pedsense bridge add/set/remove/list/recordings/remove-recordings/prune-raw``: the monitored
bridges.

Thin: parse, call :mod:`pedsense.store` / :mod:`pedsense.crowd`, print. Also what the
crowdsensing commands share (``--db``, opening the store, ``--since``/``--until``):
:mod:`pedsense.cli.bridge_status` and :mod:`pedsense.cli.ingest` import it from here.
"""

from __future__ import annotations

import json
from contextlib import contextmanager
from typing import Annotated

import typer

from pedsense.cli import PedsenseTyper, app, json_text
from pedsense.errors import InputError

bridge = PedsenseTyper(help="Monitored bridges: add, set, remove, list, status, recordings, remove-recordings, prune-raw.", no_args_is_help=True)
app.add_typer(bridge, name="bridge")

DbOption = Annotated[
    str | None,
    typer.Option("--db", help="Database URL (default: $PEDSENSE_DB_URL or a SQLite file in the data folder)."),
]

MASS_HELP = ("Deck mass per length in kg/m, if known (drawings). The consensus then takes the "
             "modal mass as m L / 2 (a uniform simply supported span) and derives each "
             "pedestrian's added-mass shift from it: more accurate than blind.")


@contextmanager
def _open(db: str | None, *, create: bool = False):  # noqa: ANN202 - yields a pedsense.store.Store
    """``with _open(db) as store``: the store at ``db``, closed at the end; only ``bridge add``
    creates a SQLite file (a mistyped path for any other command is an error, not a new
    empty database). An unknown bridge is said with the command that adds it."""
    from pedsense.store import Store, StoreNotFoundError, UnknownBridgeError
    from pedsense.store.engine import parse_url, sqlite_path

    url = parse_url(db)
    if url.get_backend_name() == "sqlite" and sqlite_path(url) is None:
        raise InputError(f"--db {db} is an in-memory database, which keeps nothing "
                         "after the command ends; give a file, e.g. sqlite:///pedsense.db")
    try:
        store = Store(db, create=create)
    except StoreNotFoundError as exc:
        where = f" --db {db}" if db is not None else ""
        raise StoreNotFoundError(f"{exc}; `pedsense bridge add NAME --span M{where}` creates it",
                                 default_location=exc.default_location) from None
    with store:
        try:
            yield store
        except UnknownBridgeError as exc:
            if exc.bridge is None or exc.summary is None:
                raise
            # the store's message says Store.add_bridge; a command line adds it so
            raise UnknownBridgeError(f"{exc.summary}; add it with: pedsense bridge add "
                                     f"{exc.bridge!r} --span M", bridge=exc.bridge,
                                     summary=exc.summary) from None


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
        # before and after from the change's own transaction: another process changing the
        # bridge meanwhile cannot make "(was ...)" wrong
        before, b = store.change_bridge(
            name, new_name=rename, span_m=span, notes=notes,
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
                       "on use the new span (to identify stored ones again with it: "
                       f"`pedsense bridge remove-recordings {b.name!r} --files PATH...`, then "
                       "ingest PATH again)")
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
        held = store.recording_count(b.name)
        if held and not with_recordings:
            raise InputError(f"bridge {b.name!r} has {held} recording(s); remove them with it "
                             "(--with-recordings) or first on their own (bridge "
                             "remove-recordings); nothing removed")
        n = store.remove_bridge(b.name, with_recordings=with_recordings)
    typer.echo(f"removed bridge {b.name!r}" + (f" and its {n} recording(s); their raw files "
                                               "stay until `pedsense bridge prune-raw`"
                                               if n else ""))


@bridge.command("prune-raw")
def bridge_prune_raw(
    dry_run: Annotated[bool, typer.Option(
        "--dry-run", help="Say what would be deleted; delete nothing.")] = False,
    db: DbOption = None,
) -> None:
    """Delete raw files no recording refers to any more (left by remove-recordings, bridge remove or a failed ingest).

    Only files untouched for an hour are deleted, so an ingest running meanwhile (which writes its raw files before its database rows) is safe; run it again later for files of recordings removed within the hour.
    """
    with _open(db) as store:
        victims = store.gc_raw(dry_run=dry_run)  # its default age: files untouched for an hour
        root = store.raw.root
    if not victims:
        typer.echo(f"no raw file to delete in {root}")
        return
    if dry_run:
        size = sum(p.stat().st_size for p in victims if p.exists())
        typer.echo(f"would delete {len(victims)} raw file(s), {size / 1e6:.1f} MB, in {root}; "
                   "nothing deleted (--dry-run)")
    else:
        typer.echo(f"deleted {len(victims)} raw file(s) no recording refers to, in {root}")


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


def parse_recording_ids(items: list[str]) -> list[tuple[int, int]]:
    """``(low, high)`` per id (``12``: ``(12, 12)``) or inclusive range (``12-40``) in
    ``items``, which may hold comma-separated lists of them."""
    out: list[tuple[int, int]] = []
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
            if a < 1 or b < a:
                raise InputError(f"not a recording range: {part!r} (ids start at 1, and a "
                                 "range runs upwards)")
            out.append((a, b))
    return out


def _ids_to_remove(store, bridge_name: str, spans: list[tuple[int, int]]) -> list[int]:  # noqa: ANN001 - a Store
    """A single id as given (the store refuses one that is not the bridge's); a range as the
    bridge's own recordings in it: ids are shared by all bridges, so one bridge's ingests
    alternating with another's leave gaps in its ids."""
    ids: list[int] = []
    for a, b in spans:
        if a == b:
            ids.append(a)
            continue
        mine = store.recording_ids(bridge_name, a, b)
        if not mine:
            raise InputError(f"no recording of bridge {bridge_name!r} has an id in {a}-{b}; "
                             "nothing removed (`bridge recordings` lists them)")
        ids.extend(mine)
    return ids


@bridge.command("remove-recordings")
def bridge_remove_recordings(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    items: Annotated[list[str], typer.Argument(
        help="Recording ids (12), ranges (12-40: the bridge's recordings with ids in it) or "
             "lists (12,15), as `bridge recordings` lists them; with --files, the files, "
             "folders or zips ingested.")],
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
                raise InputError(f"none of the {len(found)} file(s) found is stored for "
                                 f"bridge {b.name!r} (by its bytes); nothing removed")
        else:
            ids = _ids_to_remove(store, b.name, parse_recording_ids(items))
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
                  f"; {left} left (their raw files stay until `pedsense bridge prune-raw`)"))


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



def _no_zone_note(n: int) -> str:
    """`` (k of them zip members' times with no time zone ...)`` for ``k`` such start times,
    or ``""``: said by ``ingest`` and ``bridge status``."""
    if not n:
        return ""
    return (f" ({n} of them zip members' times with no time zone, taken as UTC: off by the "
            "archiving machine's UTC offset)")
