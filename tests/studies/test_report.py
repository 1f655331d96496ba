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
