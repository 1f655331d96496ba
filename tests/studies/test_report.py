"""The reproduction report puts beside each check that differs what is known of why (the
review: its 12 differing checks were explained only in docs/reproduction.md)."""

from __future__ import annotations

from pedsense.studies.common import StudyResult
from pedsense.studies.report import NO_REASON, render_html, render_markdown

META = {"generated_utc": "2026-12-22T00:00:00", "seed": 0, "workers": 1, "wall_time_s": 1.0}


def _result() -> StudyResult:
    r = StudyResult("figX", "a study", "the paper says so")
    r.check("holds", True, "1", why="never shown: it agrees")
    r.check("differs, reason known", False, "2", why="a stated reason")
    r.check("differs, no reason", False, "3")
    return r


def _rows(text: str) -> dict[str, str]:
    return {line.split("|")[1].strip(): line for line in text.splitlines()
            if line.startswith("| ") and line.count("|") == 5}


def test_markdown_gives_the_reason_beside_a_differing_check():
    rows = _rows(render_markdown([_result()], META))
    assert rows["differs, reason known"].rstrip().endswith("| a stated reason |")
    assert rows["differs, no reason"].rstrip().endswith(f"| {NO_REASON} |")
    assert "never shown" not in rows["holds"]


def test_html_gives_the_reason_too(tmp_path):
    html = render_html([_result()], META, tmp_path)
    assert "<th>why it differs</th>" in html
    assert "<td>a stated reason</td>" in html and f"<td>{NO_REASON}</td>" in html
    assert "never shown" not in html


def test_the_json_keeps_the_reason():
    checks = _result().to_dict()["checks"]
    assert [c["why_it_may_differ"] for c in checks] == ["never shown: it agrees",
                                                        "a stated reason", ""]


# ------------------------------------------------------------------ notes
def _with_note() -> StudyResult:
    r = _result()
    r.note("looks irregular", "correlation 0.98, the same for any signal")
    return r


def test_a_note_is_neither_agreeing_nor_differing():
    r = _with_note()
    (note,) = [c for c in r.checks if c.is_note]
    assert note.verdict == "note" and note.passed is None
    d = note.to_dict()
    assert d["agrees"] is None and d["verdict"] == "note"
    assert [c["verdict"] for c in r.to_dict()["checks"]] == ["agrees", "differs", "differs", "note"]
    only = StudyResult("figY", "t", "s")
    only.check("holds", True, "1")
    only.note("a reading of a plot", "x")
    assert only.agrees  # a note does not make a study differ


def test_markdown_counts_notes_apart_and_marks_them():
    md = render_markdown([_with_note()], META)
    assert "**1 of 3 checks agree with the paper. 1 statement is a note" in md
    assert "| 1/3 (+1 note) |" in md
    row = _rows(md)["looks irregular"]
    assert "| ℹ️ note | correlation 0.98, the same for any signal |  |" in row


def test_html_counts_notes_apart_too(tmp_path):
    html = render_html([_with_note()], META, tmp_path)
    assert "1 of 3 checks agree with the paper. 1 statement is a note" in html
    assert "<td class='note'>note</td>" in html


def test_cli_counts_notes_apart(tmp_path, run_cli, monkeypatch):
    from pedsense.studies import registry, report

    def fake(out, seed=0, progress=None, **kw):
        return _with_note()

    monkeypatch.setattr(registry, "STUDIES", {"figX": fake})
    monkeypatch.setattr(report, "STUDIES", registry.STUDIES)
    res = run_cli("reproduce", "figX", "--out", tmp_path / "one")
    assert res.code == 0, res.err
    assert "[note] looks irregular: correlation 0.98" in res.out
    assert "figX: 1/3 checks agree, 1 note; wrote" in res.out
    res = run_cli("reproduce", "all", "--out", tmp_path / "all", "--workers", "1")
    assert res.code == 0, res.err
    assert "1/3 checks agree with the paper, 1 note (" in res.out
