"""Assertions shared by the command-line tests (importable: tests/ is on sys.path via its conftest)."""

from __future__ import annotations

from pathlib import Path


def files(folder: Path) -> set[str]:
    """Everything under ``folder``, hidden files and folders included."""
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def one_line_error(res, *fragments: str) -> None:
    """Exit code 2 and one ``error: ...`` line on stderr that holds every fragment."""
    assert res.code == 2, (res.out, res.err)
    assert res.err.startswith("error: ") and len(res.err.strip().splitlines()) == 1, res.err
    assert "Traceback" not in res.err
    for f in fragments:
        assert f in res.err, res.err


def one_error_line(res, *needles: str) -> str:
    """Exit code 2, one line on stderr (no traceback, no warning) holding every needle, case
    ignored; returns that line."""
    assert res.code == 2, (res.code, res.out, res.err)
    assert "Traceback" not in res.err and "Warning" not in res.err, res.err
    lines = res.err.strip().splitlines()
    assert len(lines) == 1, res.err
    for n in needles:
        assert n.lower() in lines[0].lower(), (n, lines[0])
    return lines[0]
