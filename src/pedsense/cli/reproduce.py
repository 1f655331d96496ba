"""``pedsense reproduce`` (the paper's tables and figures) and ``pedsense sweep``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import app, check_workers
from pedsense.errors import InputError


def _progress(total: int, description: str):
    """A rich progress bar on stderr, when it is a terminal (stdout stays clean for --json)."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn

    from pedsense.cli import progress_bar

    bar = progress_bar(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                       TimeElapsedColumn(), console=Console(stderr=True), transient=False)
    task = bar.add_task(description, total=total)
    return bar, task


def _default_workers() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def _notes(n: int) -> str:
    """``, N note(s)`` (statements the data cannot test), or nothing."""
    return f", {n} note{'s' * (n > 1)}" if n else ""


#: what the studies write: ``<study>.<ext>`` and ``<study>_<what>.<ext>``
STUDY_FILE_TYPES = (".png", ".csv", ".json")


def _check_targets(out: Path, names: list[str], extra: tuple[str, ...] = ()) -> None:
    """One-line error, before any work, for a folder (or a device, a FIFO, a socket) in ``out``
    where a study writes a file."""
    from pedsense.cli._files import not_a_regular_file

    if not out.is_dir():
        return
    for entry in sorted(out.iterdir()):
        study_file = entry.suffix in STUDY_FILE_TYPES and any(
            entry.name.startswith((f"{n}.", f"{n}_")) for n in names)
        if not (study_file or entry.name in extra):
            continue
        kind = "a folder" if entry.is_dir() else not_a_regular_file(entry)
        if kind is not None:
            raise InputError(f"{entry} is {kind}, where reproduce writes a file")


@app.command("reproduce")
def reproduce_cmd(
    what: Annotated[str, typer.Argument(
        help="table3, fig4, fig5, fig7, fig8, fig9, fig11 ... fig19, or all.")] = "all",
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Output directory.")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout.")] = False,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Ambient-excitation seed.")] = 0,
    seeds: Annotated[int, typer.Option(
        "--seeds", min=0, max=1000,
        help="table3: also summarise over this many seeds (files only; at most 1000).")] = 20,
    workers: Annotated[int | None, typer.Option(
        "--workers", min=1, help="Processes for 'all' (default: up to 2 cores).")] = None,
) -> None:
    """Reproduce the paper's Table 3 and figures (data, PNGs, and for 'all' a report)."""
    from pedsense.studies.common import limit_blas_threads
    from pedsense.studies.registry import WORK_UNITS, run_study, study_names

    limit_blas_threads(1)

    names = study_names()
    if what != "all" and what not in names:
        raise InputError(f"unknown study {what!r}; choose from {', '.join(names)} or all")
    if what == "table3" and json_out and out is None:
        from pedsense.studies.table3 import run_table3

        data = run_table3(seed)
        typer.echo(json.dumps({"scenarios": data["scenarios"]}, indent=2))
        return
    if out is None:
        raise InputError("give --out DIR")
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} exists and is not a directory")
    # every study writes into a temporary folder; its files are moved into --out only when
    # it has finished, so a failure leaves nothing new (see write_staged)
    from pedsense.cli._files import write_staged

    if what == "all":
        from pedsense.studies.report import REPORT_FILES, reproduce_all

        check_workers(workers)
        _check_targets(out, names, REPORT_FILES)
        n_workers = workers or _default_workers()
        bar, task = _progress(len(names), "reproducing the paper")
        with bar:
            def done(name: str, _r) -> None:
                bar.update(task, advance=1, description=f"done {name}")

            def write_all(stage: Path) -> list[Path]:
                nonlocal summary
                summary = reproduce_all(stage, seed=seed, workers=n_workers, on_done=done)
                files = sorted(p for p in stage.iterdir() if p.name not in REPORT_FILES)
                return files + [stage / f for f in REPORT_FILES]  # the report last

            summary: dict = {}
            write_staged([("reproduce all", out, write_all)])
        counts = summary["checks"]
        if json_out:
            typer.echo(json.dumps(summary, indent=2))
        else:
            typer.echo(f"wrote {out / 'report.md'} and {out / 'report.html'}: "
                       f"{counts['agree']}/{counts['checks']} checks agree with the paper"
                       f"{_notes(counts['notes'])} ({summary['meta']['wall_time_s']:.0f} s)")
        return
    _check_targets(out, [what])
    kwargs = {"n_seeds": seeds} if what == "table3" else {}
    units = WORK_UNITS.get(what, 1) if what != "table3" else 3 + 3 * seeds
    bar, task = _progress(units, what)
    with bar:
        def write_study(stage: Path) -> list[Path]:
            nonlocal result
            result = run_study(what, stage, seed=seed,
                               progress=lambda: bar.update(task, advance=1), **kwargs)
            return list(result.files)

        result = None
        files = write_staged([(f"reproduce {what}", out, write_study)])
        bar.update(task, completed=units)
    if json_out:
        if what == "table3":
            typer.echo(json.dumps({"scenarios": result.findings["scenarios"]}, indent=2))
        else:
            typer.echo(json.dumps(result.to_dict(), indent=2))
        return
    from pedsense.studies.common import count_checks

    agree, total, notes = count_checks(result.checks)
    for c in result.checks:
        typer.echo(f"[{c.verdict}] {c.statement}: {c.measured}")
    typer.echo(f"{what}: {agree}/{total} checks agree{_notes(notes)}; wrote "
               + ", ".join(str(p) for p in files))


@app.command("sweep")
def sweep_cmd(
    sweep_file: Annotated[Path | None, typer.Argument(
        help="Sweep TOML: a scenario plus a \\[sweep] table (pedsense sweep --example prints one).",
        show_default=False)] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="Results table (.csv or .parquet); default SWEEP_results.csv.")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", min=1, help="Processes (default: all local cores).")] = None,
    example: Annotated[bool, typer.Option(
        "--example", help="Print the example sweep file (the paper's standing case, 40 cases) and "
        "exit: pedsense sweep --example > my_sweep.toml")] = False,
) -> None:
    """Run a parametric sweep: every case simulated and identified, one table row each."""
    from pedsense.studies.sweep import EXAMPLE_SWEEP_PATH, load_sweep, run_sweep, write_table

    if example:
        if sweep_file is not None or out is not None or workers is not None:
            raise InputError("--example prints the example sweep file and takes no SWEEP_FILE, "
                             "--out or --workers")
        typer.echo(EXAMPLE_SWEEP_PATH.read_text(encoding="utf-8"), nl=False)
        return
    if sweep_file is None:
        raise InputError("give a SWEEP_FILE (pedsense sweep --example > my_sweep.toml writes one "
                         "to start from)")
    check_workers(workers)
    if out is not None and out.suffix.lower() not in (".csv", ".parquet"):
        raise InputError(f"{out}: results must be .csv or .parquet")
    spec = load_sweep(sweep_file)
    target = out or sweep_file.with_name(f"{sweep_file.stem}_results.csv")
    from pedsense.cli._files import check_output_file

    check_output_file("--out", target)  # before the sweep's work, not after it
    n_workers = workers or max(1, os.cpu_count() or 1)
    bar, task = _progress(len(spec.cases), f"sweep {sweep_file.name}")
    with bar:
        df = run_sweep(spec, workers=n_workers, progress=lambda: bar.update(task, advance=1))
    write_table(df, target)
    typer.echo(f"wrote {target}: {len(df)} case(s), parameters {', '.join(spec.parameters)}")
