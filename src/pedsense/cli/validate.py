"""``pedsense validate``: random simulated scenarios, identification run blind, success rates."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import app, check_plot_path, check_workers, progress_bar
from pedsense.errors import InputError

#: Upper bounds, as ``sweep`` has one (100 000 cases): 1e8 cases would run for weeks with no
#: word (the bad-input audit). 100 000 cases take about two hours on two cores.
MAX_VALIDATE_CASES = 100_000
#: Pedestrians per bridge for ``--crowd`` (a crowd of 1 000 takes one to two minutes a bridge).
MAX_CROWD_CROSSINGS = 1_000

#: Default crowd size of ``--crossings``.
CROSSINGS_DEFAULT = 20

#: ``--plot``: errors beyond this many percent are drawn in the outermost bins (and counted in
#: the panel's text), one record's and a crowd's.
PLOT_CLIP_PCT = 5.0
CROWD_PLOT_CLIP_PCT = 3.0


@app.command("validate")
def validate_command(
    cases: Annotated[int, typer.Option("--cases", help="Number of random scenarios.")] = 300,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the scenario draws.")] = 0,
    workers: Annotated[int | None, typer.Option("--workers", help="Worker processes (default: all cores).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary and per-case results as JSON.")] = False,
    crowd: Annotated[
        bool,
        typer.Option("--crowd", help="Crowd metric instead: --cases random bridges, each crossed "
                     "by --crossings random pedestrians, blind consensus (f_b1 within 0.5 %)."),
    ] = False,
    crossings: Annotated[
        int, typer.Option("--crossings", help="Pedestrians per bridge with --crowd.")
    ] = CROSSINGS_DEFAULT,
    hinted: Annotated[
        bool, typer.Option("--hinted", help="With --crowd: give identification the pedestrians' "
                           "activity, mass, position/speed and the bridge's span and mass.")
    ] = False,
    known_bridge_mass: Annotated[
        bool, typer.Option("--known-bridge-mass", help="With --crowd: blind records, but the "
                           "consensus knows each bridge's modal mass (its drawings).")
    ] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Write the f_b1 error histograms (blind and hinted, with the "
                     "success window and the pedestrians' added-mass shift; with --crowd the "
                     "consensus's and the oracle's) to this image (.png, .pdf, .svg, .jpg or "
                     ".jpeg); folders missing on its path are created."),
    ] = None,
) -> None:
    """Validate identification on random scenarios (f_b1 1.5-8 Hz, spans 15-50 m, all activities)."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn
    from rich.table import Table

    from pedsense.signal.validate import CONFIDENT_NOISE_P, validate

    # checked before any progress bar is drawn
    if not 1 <= cases <= MAX_VALIDATE_CASES:
        raise InputError(f"--cases must be between 1 and {MAX_VALIDATE_CASES:,}, got {cases}")
    if seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {seed}")
    check_workers(workers)
    if crowd and not 1 <= crossings <= MAX_CROWD_CROSSINGS:
        raise InputError(f"--crossings must be between 1 and {MAX_CROWD_CROSSINGS:,}, got {crossings}")
    if (hinted or known_bridge_mass) and not crowd:
        flag = "--hinted" if hinted else "--known-bridge-mass"
        raise InputError(f"{flag} applies to the crowd metric: add --crowd")
    if hinted and known_bridge_mass:
        raise InputError("--hinted and --known-bridge-mass exclude each other (hinted records "
                         "are already corrected)")
    if crossings != CROSSINGS_DEFAULT and not crowd:
        raise InputError("--crossings applies to the crowd metric: add --crowd")
    if plot is not None:
        check_plot_path(plot)
    if crowd:
        _crowd(cases, seed, workers, as_json, crossings, hinted, known_bridge_mass, plot)
        return
    console = Console(stderr=as_json)
    with progress_bar(TextColumn("validate"), BarColumn(), MofNCompleteColumn(),
                      TimeElapsedColumn(), console=console, transient=as_json) as prog:
        task = prog.add_task("cases", total=cases)
        results, summary = validate(cases, seed, workers=workers,
                                    progress=lambda _r: prog.advance(task))
    if plot is not None:
        _save(validation_figure(results, summary, f"pedsense validate: {cases} cases, seed {seed}"),
              plot)
    if as_json:
        typer.echo(json.dumps({"cases": cases, "seed": seed, "summary": summary,
                               "results": [r.to_dict() for r in results]}, indent=2))
        return
    t = Table(title=f"pedsense validate: {cases} cases, seed {seed}")
    # headers broken by hand and no cell wrapped: the table is 77 columns wide at most, so an
    # 80-column terminal shows every value whole
    for col in ("activity", "n", "blind\nok", "hinted\nok", "ceiling\nblind/\nhinted",
                "|err|\nmedian/\np95", "f_b2 ok\n(n)"):
        t.add_column(col, justify="right" if col != "activity" else "left", no_wrap=True)

    def pct(x: float | None) -> str:
        return "—" if x is None else f"{100 * x:.1f}"

    def err(x: float | None) -> str:
        return "inf" if x is None else f"{x:.2f}"

    for name, s in summary.items():
        t.add_row(name, str(s["n"]), pct(s["blind_f1_success"]), pct(s["hinted_f1_success"]),
                  f"{pct(s['blind_f1_ceiling'])}/{pct(s['hinted_f1_ceiling'])}",
                  f"{err(s['blind_f1_median_abs_error_pct'])}/{err(s['blind_f1_p95_abs_error_pct'])}",
                  f"{pct(s['f2_success'])} ({s['f2_considered']})")
    console.print(t)
    console.print("rates and errors in %. ok: f_b1 within 1 % of the empty-bridge value; "
                  "blind = no hints; hinted = activity, mass, position/speed, span and bridge mass given (empty-bridge "
                  "correction); ceiling = expected success rate of an ideal unbiased estimator "
                  "scattering at the output-only variance floor around the coupled f_b1 (the "
                  "mean over the cases of its chance to land within 1 %, not a count of cases; "
                  "fixed pedestrians: the coupled mode, their damping included; walkers: the "
                  "crossing-mean coupled f_b1 with the bridge's own damping, a loose bound; "
                  "blind includes the pedestrian's mass shift, hinted removes it); "
                  "|err| = blind f_b1 error (inf: too many records found no f_b1 "
                  "for this quantile); f_b2 counted (n) where below 80 % of Nyquist.")
    parts = [f"{name} {pct(s['bridge_mass_f1_success'])} %" for name, s in summary.items()
             if name != "all" and s.get("bridge_mass_f1_success") is not None]
    if parts:
        console.print("bridge mass known (activity, span and the bridge's mass per length given; "
                      "the person's mass and position unknown, a prior stands in): f_b1 ok for "
                      + ", ".join(parts))
    a = summary["all"]
    if a["confident_cases"]:
        parts = ", ".join(f"{name} {pct(s['confident_f1_success'])} % of {s['confident_cases']}"
                          for name, s in summary.items() if name != "all" and s["confident_cases"])
        console.print(f"confident (blind lowest mode's noise p-value < {CONFIDENT_NOISE_P:g}): "
                      f"f_b1 ok in {pct(a['confident_f1_success'])} % of {a['confident_cases']} "
                      f"cases ({parts})")


def _crowd(trials: int, seed: int, workers: int | None, as_json: bool, crossings: int,
           hinted: bool, known_bridge_mass: bool, plot: Path | None = None) -> None:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn
    from rich.table import Table

    from pedsense.crowd.validate import crowd_validation

    console = Console(stderr=as_json)
    with progress_bar(TextColumn(f"crowd validate (N = {crossings})"), BarColumn(),
                      MofNCompleteColumn(), TimeElapsedColumn(), console=console,
                      transient=as_json) as prog:
        task = prog.add_task("trials", total=trials)
        out = crowd_validation(crossings, trials, seed, workers, hinted=hinted,
                               known_bridge_mass=known_bridge_mass,
                               progress=lambda _r: prog.advance(task))
    mode = " (hinted)" if hinted else " (blind records, bridge mass known)" if known_bridge_mass \
        else " (blind)"
    if plot is not None:
        _save(crowd_validation_figure(out, f"pedsense validate --crowd: {trials} bridges x "
                                      f"{crossings} crossings, seed {seed}{mode}"), plot)
    if as_json:
        typer.echo(json.dumps(out, indent=2))
        return
    s = out["summary"]

    def err(x: float | None) -> str:
        return "missed" if x is None else f"{x:.2f} %"

    t = Table(title=f"pedsense validate --crowd: {trials} bridges x {crossings} crossings, "
              f"seed {seed}{mode}")
    for col in ("f_b1 within 0.5 %", "f_b1 found", "reachable", "oracle",
                "median |err| f_b1", "p95 |err| f_b1", "f_b2 within 0.5 % (n)"):
        t.add_column(col, justify="right")
    t.add_row(_percent(s["f1_success"]), _percent(s["f1_found"]), _percent(s["f1_reachable"]),
              _percent(s.get("f1_oracle_success")),
              err(s["f1_median_abs_error_pct"]), err(s["f1_p95_abs_error_pct"]),
              f"{_percent(s['f2_success'])} ({s['f2_considered']})")
    console.print(t)
    console.print(f"nearest: {_percent(s.get('f1_nearest_success'))} of trials have the consensus mode "
                  "nearest f_b1 within 0.5 % (the looser reading used until 2026-12-15).")
    console.print("f_b1 is the consensus's lowest mode (its |err| too, however far off); found: "
                  "within 3 % of f_b1; reachable: trials in which some "
                  "pedestrian's coupled f_b1 (what their noise-free record holds, added mass "
                  "included) is within 0.5 % of the empty bridge, a reference for the blind "
                  "metric: without it, a consensus within its records' range cannot hit; "
                  "oracle (blind runs): the same records averaged by a consensus that knew each "
                  "pedestrian's added mass exactly and which peak is f_b1, a reference for what "
                  "correcting the mass could reach with these per-record estimates.")


def _percent(x: float | None) -> str:
    """A share as a percentage (``0.953`` -> ``"95.3 %"``), ``"—"`` for none."""
    return "—" if x is None else f"{100 * x:.1f} %"


def _save(fig, out: Path) -> None:  # noqa: ANN001 - a Figure
    from pedsense.cli._files import write_figure

    write_figure(fig, out, dpi=110)


def _clipped(values: list[float], clip: float) -> tuple[list[float], int]:
    """Finite errors clipped into [-clip, clip] (drawn in the outermost bins), and how many
    were beyond it."""
    import numpy as np

    v = np.asarray([x for x in values if np.isfinite(x)], float)
    return list(np.clip(v, -clip, clip)), int(np.sum(np.abs(v) > clip))


def _error_panel(ax, clip: float, window: float, series: list[tuple[str, list[float], dict]],
                 text: str) -> None:  # noqa: ANN001 - an Axes
    """One histogram panel: each series' errors (%) clipped at +-clip, the success window
    shaded, and a text box."""
    import numpy as np

    width = 0.25 if clip > 3 else 0.1
    edges = np.arange(-clip, clip + width / 2, width)
    edges[0], edges[-1] = -clip - width, clip + width  # the clipped values' bins
    ax.axvspan(-window, window, color="tab:green", alpha=0.12, lw=0,
               label=f"success: within {window:g} %")
    ax.axvline(0.0, color="0.4", lw=0.6)
    for name, values, style in series:
        counts, _ = np.histogram(values, bins=edges)
        ax.stairs(counts, edges, label=name, **style)
    ax.set_xlim(edges[0], edges[-1])
    from matplotlib.ticker import MaxNLocator

    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("f_b1 error against the empty bridge (%)")
    ax.text(0.02, 0.97, text, transform=ax.transAxes, va="top", ha="left", fontsize=7.5,
            bbox={"boxstyle": "round", "fc": "white", "ec": "0.8", "alpha": 0.9})


def validation_figure(results: list, summary: dict, title: str):  # noqa: ANN201 - a Figure
    """One panel per activity: the blind and hinted f_b1 errors of ``pedsense validate``, the
    pedestrians' added-mass shift (the coupled f_b1 against the empty one: what a blind
    estimator without error would read) and the 1 % success window."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [a for a in summary if a != "all"]
    # each panel its own count axis: a walker's added-mass shifts pile into one bin and would
    # flatten the standing and jumping histograms on a shared one
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.8), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        rs = [r for r in results if r.activity == name]
        s = summary[name]
        blind, b_out = _clipped([r.blind_error_pct for r in rs], PLOT_CLIP_PCT)
        hinted, h_out = _clipped([r.hinted_error_pct for r in rs], PLOT_CLIP_PCT)
        shift, _ = _clipped([100.0 * (r.coupled_f1_hz / r.true_f1_hz - 1.0) for r in rs
                             if r.coupled_f1_hz is not None], PLOT_CLIP_PCT)
        none_b = sum(r.blind_f1_hz is None for r in rs)
        none_h = sum(r.hinted_f1_hz is None for r in rs)

        text = (f"{name}: {len(rs)} cases\n"
                f"blind ok {_percent(s['blind_f1_success'])} (ceiling {_percent(s['blind_f1_ceiling'])})\n"
                f"hinted ok {_percent(s['hinted_f1_success'])}\n"
                f"beyond ±{PLOT_CLIP_PCT:g} %: blind {b_out}, hinted {h_out}\n"
                f"no f_b1 found: blind {none_b}, hinted {none_h}")
        _error_panel(ax, PLOT_CLIP_PCT, 1.0, [
            ("blind", blind, {"fill": True, "color": "tab:blue", "alpha": 0.55}),
            ("hinted", hinted, {"color": "tab:orange", "lw": 1.4}),
            ("added-mass shift (coupled f_b1)", shift,
             {"color": "0.2", "ls": "--", "lw": 1.0}),
        ], text)
        ax.set_title(name)
    axes[0][0].set_ylabel("cases")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.suptitle(title + f" (errors beyond ±{PLOT_CLIP_PCT:g} % in the outermost bins)", fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    return fig


def crowd_validation_figure(out: dict, title: str):  # noqa: ANN201 - a Figure
    """The consensus f_b1 errors of ``pedsense validate --crowd`` (its lowest mode), the
    oracle's, and the 0.5 % success window."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rs = out["results"]
    tol = float(out["tolerance_pct"])
    s = out["summary"]
    cons, c_out = _clipped([r["f1_error_pct"] for r in rs if r["f1_error_pct"] is not None],
                           CROWD_PLOT_CLIP_PCT)
    oracle, o_out = _clipped([r["oracle_f1_error_pct"] for r in rs
                              if r.get("oracle_f1_error_pct") is not None], CROWD_PLOT_CLIP_PCT)
    none = sum(r["f1_error_pct"] is None for r in rs)

    series = [("consensus (lowest mode)", cons, {"fill": True, "color": "tab:blue", "alpha": 0.55})]
    if oracle:
        series.append(("oracle (added masses known)", oracle,
                       {"color": "0.2", "ls": "--", "lw": 1.0}))
    text = (f"{len(rs)} trials\nf_b1 within {tol:g} %: {_percent(s['f1_success'])}\n"
            f"oracle: {_percent(s.get('f1_oracle_success'))}\n"
            f"beyond ±{CROWD_PLOT_CLIP_PCT:g} %: {c_out} (oracle {o_out})\nno mode: {none}")
    fig, ax = plt.subplots(figsize=(6.0, 4.1))
    _error_panel(ax, CROWD_PLOT_CLIP_PCT, tol, series, text)
    ax.set_ylabel("trials")
    ax.set_title(title, fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=7.5, frameon=False)
    return fig
