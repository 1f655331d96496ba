"""``pedsense bridge status``: a bridge's consensus modes, their history per window, flags.

Thin: parse, call :func:`pedsense.crowd.status.bridge_status`, print (:func:`status_lines`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import check_plot_path, json_text
from pedsense.cli.bridge import DbOption, _no_zone_note, _open, _parse_time, bridge
from pedsense.crowd.start_times import ZIP_MEMBER_LOCAL_SOURCE
from pedsense.errors import InputError

#: Windows the status table lists without --all-windows (the latest ones).
TABLE_ROWS = 8


@bridge.command("status")
def bridge_status_command(
    name: Annotated[str, typer.Argument(help="Bridge name.")],
    db: DbOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="JSON output.")] = False,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the frequency history as an image (.png, .pdf, .svg, .jpg or .jpeg).")] = None,
    csv_out: Annotated[Path | None, typer.Option("--csv", help="Write the history as a CSV table: one row per window and baseline mode (frequency, shift, band, flagged, support, status).")] = None,
    window: Annotated[str, typer.Option("--window", help="Tracking window: day, week or a number of days.")] = "week",
    baseline_windows: Annotated[int | None, typer.Option("--baseline-windows", help="Leading windows forming the baseline (default 4, or all but the last when 4 or fewer windows have data).")] = None,
    baseline_since: Annotated[str | None, typer.Option(
        "--baseline-since", help="The baseline as a period instead, from this time (ISO 8601, "
                                 "as --since; with --baseline-until): e.g. a whole first year, "
                                 "so that it spans the seasons.")] = None,
    baseline_until: Annotated[str | None, typer.Option(
        "--baseline-until", help="End of the baseline period (as --baseline-since).")] = None,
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
    baseline: tuple | int | None = baseline_windows
    if baseline_since is not None or baseline_until is not None:
        if baseline_since is None or baseline_until is None:
            raise InputError("give both --baseline-since and --baseline-until (the baseline "
                             "period), or --baseline-windows N")
        if baseline_windows is not None:
            raise InputError("give either --baseline-windows or a baseline period "
                             "(--baseline-since/--baseline-until), not both")
        baseline = (_parse_time("--baseline-since", baseline_since),
                    _parse_time("--baseline-until", baseline_until))
        if baseline[1] <= baseline[0]:
            raise InputError(f"--baseline-until ({baseline_until}) must be after "
                             f"--baseline-since ({baseline_since})")
    if min_window < 1:
        raise InputError(f"--min-window-recordings must be at least 1, got {min_window}")
    t_since = _parse_time("--since", since)
    t_until = _parse_time("--until", until)
    if t_since is not None and t_until is not None and t_until <= t_since:
        raise InputError(f"--until ({until}) must be after --since ({since})")
    with _open(db) as store:
        result = bridge_status(store, name, scheme=window, baseline=baseline,
                               k_sigma=k_sigma, threshold_pct=threshold,
                               min_window_recordings=min_window,
                               estimator=estimator, since=t_since, until=t_until,
                               baseline_from_all=True,
                               **({"modal_mass_kg": None} if ignore_mass else {}))
        status, tracking = result.to_dict(), result.tracking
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
