"""``reproduce all``: run every study and write a self-contained report.

Files of each study are written first; ``summary.json``, ``report.md`` and
``report.html`` are written last and atomically, so a crash never leaves a
report that claims to be complete. A stale report from an earlier run is
removed before the studies start.
"""

from __future__ import annotations

import base64
import html
import platform
import time
from collections.abc import Callable, Sequence
from concurrent.futures import as_completed
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pedsense.recordings.writers import atomic_write_text
from pedsense.studies import paper
from pedsense.studies.common import (
    Check,
    StudyResult,
    count_checks,
    limit_blas_threads,
    process_pool,
    write_json,
)
from pedsense.studies.registry import STUDIES, run_study

REPORT_FILES = ("report.md", "report.html", "summary.json")


def _run_one(name: str, out: str, seed: int) -> StudyResult:
    return run_study(name, out, seed=seed)


def run_studies(names: Sequence[str], out: str | Path, seed: int = 0, workers: int = 1,
                on_done: Callable[[str, StudyResult], None] | None = None) -> list[StudyResult]:
    """Run ``names`` (in parallel over ``workers`` processes when > 1), in the given order."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, StudyResult] = {}
    limit_blas_threads(1)
    if workers <= 1 or len(names) <= 1:
        for n in names:
            results[n] = run_study(n, out, seed=seed)
            if on_done:
                on_done(n, results[n])
    else:
        with process_pool(workers) as pool:
            futs = {pool.submit(_run_one, n, str(out), seed): n for n in names}
            for fut in as_completed(futs):
                n = futs[fut]
                results[n] = fut.result()
                if on_done:
                    on_done(n, results[n])
    return [results[n] for n in names]


def reproduce_all(out: str | Path, seed: int = 0, workers: int = 1,
                  on_done: Callable[[str, StudyResult], None] | None = None,
                  names: Sequence[str] | None = None) -> dict[str, Any]:
    """Every study, then ``summary.json``, ``report.md`` and ``report.html`` (last); returns the
    summary (``{"meta", "checks": {"agree", "checks", "notes"}, "studies"}``)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for f in REPORT_FILES:
        (out / f).unlink(missing_ok=True)
    tic = time.perf_counter()
    results = run_studies(list(names or STUDIES), out, seed, workers, on_done)
    wall = time.perf_counter() - tic
    meta = {
        "generated_utc": datetime.now(UTC).strftime("%Y-%m-%d %H:%M:%S"),
        "seed": seed, "workers": workers, "wall_time_s": wall,
        "python": platform.python_version(),
    }
    agree, total, notes = count_checks(_all_checks(results))
    summary = {"meta": meta, "checks": {"agree": agree, "checks": total, "notes": notes},
               "studies": [r.to_dict() for r in results]}
    write_json(out / "summary.json", summary)
    atomic_write_text(out / "report.html", render_html(results, meta, out))
    atomic_write_text(out / "report.md", render_markdown(results, meta))
    return summary


# ------------------------------------------------------------------ rendering
def _fmt_hz(v: float | None) -> str:
    return "—" if v is None else f"{v:.3f}"


def _err(v: float | None, t: float) -> str:
    return "—" if v is None else f"{100 * (v - t) / t:+.2f} %"


def _table3_rows(r: StudyResult) -> list[list[str]]:
    rows = []
    for s in r.findings["scenarios"]:
        for n in range(3):
            t = s["true_hz"][n]
            rows.append([s["name"], f"f_b{n + 1}", f"{paper.TABLE3_HZ[s['name']][n]:.3f}",
                         f"{paper.TABLE3_ERROR_PCT[s['name']][n]:.2f} %",
                         _fmt_hz(s["paper_method_hz"][n]), _err(s["paper_method_hz"][n], t),
                         _fmt_hz(s["pedsense_hz"][n]), _err(s["pedsense_hz"][n], t),
                         f"{t:.3f}", f"{s['coupled_hz'][n]:.3f}"])
    return rows


T3_HEAD = ["scenario", "mode", "paper (Hz)", "paper's stated |error| (vs its true values)",
           "paper method (Hz)", "error vs true FE", "pedsense (Hz)", "error vs true FE",
           "true FE (Hz)", "coupled (Hz)"]


def _seed_rows(r: StudyResult) -> list[list[str]]:
    rows = []
    for s in r.findings.get("over_seeds", []):
        pm = s["paper_method_hz"]
        ps = s["pedsense_hz"]
        e = s["pedsense_fb1_abs_error_vs_coupled_pct"]
        rows.append([
            s["name"],
            " / ".join(f"{x.get('median', float('nan')):.3f}" for x in pm),
            " / ".join(f"{x:.0%}" for x in s["paper_method_within_one_bin_fraction"]),
            " / ".join(f"{x.get('median', float('nan')):.3f}±{x.get('std', float('nan')):.3f}" for x in ps),
            f"{e.get('median', float('nan')):.3f} % / {e.get('max', float('nan')):.3f} %",
            f"{s['pedsense_fb1_within_0p3pct_of_coupled_fraction']:.0%}",
            f"{s['coupled_hz'][0]:.4f}",
        ])
    return rows


SEED_HEAD = ["scenario", "paper method median f_b1/2/3 (Hz)", "within 1 bin of paper",
             "pedsense median±σ f_b1/2/3 (Hz)", "pedsense abs. f_b1 error median / max",
             "f_b1 ≤ 0.3 %", "coupled f_b1 (Hz)"]


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


#: What the report says of a differing check whose study gives no reason.
NO_REASON = "no reason known; docs/reproduction.md discusses the study"


def _why(c: Any) -> str:
    """The "why it differs" cell: empty for a check that agrees and for a note."""
    if c.passed or c.is_note:
        return ""
    return c.why or NO_REASON


#: the verdict column: markdown mark and HTML text per verdict
_MARK = {"agrees": "✅", "differs": "❌", "note": "ℹ️ note"}


def _all_checks(results: list[StudyResult]) -> list[Check]:
    return [c for r in results for c in r.checks]


def _count_cell(checks: list[Check]) -> str:
    """``agreeing/checks``, with the notes beside them when there are any."""
    agree, total, notes = count_checks(checks)
    return f"{agree}/{total}" + (f" (+{notes} note{'s' * (notes > 1)})" if notes else "")


def _headline(results: list[StudyResult]) -> str:
    agree, total, notes = count_checks(_all_checks(results))
    out = f"{agree} of {total} checks agree with the paper."
    if notes == 1:
        out += " 1 statement is a note: the computed data cannot test it (shown, not counted)."
    elif notes:
        out += (f" {notes} statements are notes: the computed data cannot test them (shown, not "
                "counted).")
    return out


def _pngs(r: StudyResult) -> list[str]:
    return [p.name for p in r.files if p.suffix == ".png"]


def render_markdown(results: list[StudyResult], meta: dict[str, Any]) -> str:
    out = [
        "# pedsense: reproduction of *Pedestrian-sensed indirect footbridge frequency identification*",
        "",
        f"Generated {meta['generated_utc']} UTC by `pedsense reproduce all` (seed {meta['seed']}, "
        f"{meta['workers']} worker(s), {meta['wall_time_s']:.0f} s). Each study shows the paper's "
        "statement, the figure reproduced from simulation, and each statement checked on the "
        "computed data (✅ agrees, ❌ differs — differences are reported, not hidden; ℹ️ note: a "
        "statement the computed data cannot test, such as a reading of a plot or a consequence "
        "of the set-up alone).",
        "",
        f"**{_headline(results)}**",
        "",
        "| study | checks agreeing |",
        "|---|---|",
    ]
    out += [f"| [{r.name}](#{r.name}) {r.title} | {_count_cell(r.checks)} |" for r in results]
    for r in results:
        out += ["", f"## {r.name}", "", f"### {r.title}", "", f"> **Paper:** {r.paper_statement}", ""]
        if r.name == "table3":
            out += [_md_table(T3_HEAD, _table3_rows(r)), ""]
            if r.findings.get("over_seeds"):
                out += [f"Over {r.findings['n_seeds']} ambient seeds:", "",
                        _md_table(SEED_HEAD, _seed_rows(r)), ""]
            out += [
                "Set-up inferred from the paper's numbers: a 1 ms Newmark step (its f_b3 is 0.39 % low, "
                "the period elongation at 1 ms) and a 2201-sample walking record (3.544 and 14.357 Hz "
                "are bins of 1/22.01 Hz). True = FE model of §3.1; coupled = bridge with the standing "
                "pedestrian attached (walking: averaged over the crossing, weighted by φ²).", ""]
            alt = r.findings.get("at_pedsense_default_step")
            if alt:
                out += ["With pedsense's default 0.5 ms step (seed "
                        f"{r.findings['seed']}), paper method: " + "; ".join(
                            f"{s['name']} " + " / ".join(_fmt_hz(v) for v in s["paper_method_hz"])
                            for s in alt["scenarios"]) + " Hz.", ""]
        for png in _pngs(r):
            out += [f"![{r.name}]({png})", ""]
        out += ["| paper's statement | agrees | measured | why it differs |", "|---|---|---|---|"]
        out += [f"| {_md_cell(c.statement)} | {_MARK[c.verdict]} | {_md_cell(c.measured)} "
                f"| {_md_cell(_why(c))} |" for c in r.checks]
        data = [p.name for p in r.files if p.suffix != ".png"]
        out += ["", "Data: " + ", ".join(f"[{d}]({d})" for d in data)]
    out += ["", "---", "", "All numbers above are computed by this run; see `summary.json` for every "
            "finding.", ""]
    return "\n".join(out)


_CLASS = {"agrees": "ok", "differs": "bad", "note": "note"}


def _h(s: Any) -> str:
    return html.escape(str(s))


def _html_table(head: list[str], rows: list[list[str]]) -> str:
    th = "".join(f"<th>{_h(x)}</th>" for x in head)
    trs = "".join("<tr>" + "".join(f"<td>{_h(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{th}</tr>{trs}</table>"


def render_html(results: list[StudyResult], meta: dict[str, Any], out: Path) -> str:
    """One HTML file with every PNG embedded (base64), no external resources."""
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>pedsense reproduction</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
        "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 6px;"
        "font-size:90%}.ok{color:#070}.bad{color:#b00}.note{color:#555}blockquote{background:#f4f4f4;padding:.5em;"
        "margin:.5em 0}img{max-width:100%}</style></head><body>",
        "<h1>pedsense: reproduction of <i>Pedestrian-sensed indirect footbridge frequency "
        "identification</i></h1>",
        f"<p>Generated {_h(meta['generated_utc'])} UTC, seed {meta['seed']}, "
        f"{meta['wall_time_s']:.0f} s. <b>{_h(_headline(results))}</b></p>",
    ]
    for r in results:
        parts.append(f"<h2 id='{r.name}'>{_h(r.name)}: {_h(r.title)}</h2>")
        parts.append(f"<blockquote><b>Paper:</b> {_h(r.paper_statement)}</blockquote>")
        if r.name == "table3":
            parts.append(_html_table(T3_HEAD, _table3_rows(r)))
            if r.findings.get("over_seeds"):
                parts.append(f"<p>Over {r.findings['n_seeds']} ambient seeds:</p>")
                parts.append(_html_table(SEED_HEAD, _seed_rows(r)))
        for png in _pngs(r):
            b64 = base64.b64encode((out / png).read_bytes()).decode("ascii")
            parts.append(f"<img alt='{_h(png)}' src='data:image/png;base64,{b64}'>")
        rows = "".join(
            f"<tr><td>{_h(c.statement)}</td><td class='{_CLASS[c.verdict]}'>"
            f"{c.verdict}</td><td>{_h(c.measured)}</td>"
            f"<td>{_h(_why(c))}</td></tr>"
            for c in r.checks)
        parts.append("<table><tr><th>paper's statement</th><th></th><th>measured</th>"
                     f"<th>why it differs</th></tr>{rows}</table>")
    parts.append("</body></html>")
    return "\n".join(parts)
