"""Output files of the CLI: everything written into place only once every writer succeeded."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Callable
from contextvars import ContextVar
from pathlib import Path

from pedsense.errors import InputError
from pedsense.recordings.bundle import special_file_kind as not_a_regular_file

#: A staged write: (what asked for it, the folder its files go to, writer). The writer is
#: given a temporary folder inside that folder and returns the files it wrote there.
StagedWrite = tuple[str, Path, Callable[[Path], list[Path]]]

#: The running command's path-valued options as typed, by every spelling of the option
#: (``--out`` and ``-o``): typer's ``Path`` drops a trailing separator, the one sign that a
#: folder was meant. Set by :class:`pedsense.cli.PedsenseCommand` while parsing.
TYPED_PATHS: ContextVar[dict[str, str] | None] = ContextVar("pedsense_typed_paths", default=None)

#: The path separators a typed path may end in (``/``; also ``\\`` on Windows).
SEPARATORS = tuple(s for s in (os.sep, os.altsep) if s)


def check_output_file(what: str, path: Path) -> None:
    """One-line error, before any work, for an output file that is typed as a folder (ends in a
    path separator), is a folder or something other than a regular file (a device, a FIFO, a
    socket: moving the written file into place would replace it), or whose folder cannot be
    made or written (the nearest existing ancestor is a file or read-only)."""
    typed = (TYPED_PATHS.get() or {}).get(what)
    if typed is not None and typed.endswith(SEPARATORS):
        raise InputError(f"{what} {typed} ends in {typed[-1]!r}, which names a folder; "
                         f"{what} takes a file name")
    if path.is_dir():
        raise InputError(f"{what} {path} is a folder, not a file")
    kind = not_a_regular_file(path)
    if kind is not None:
        raise InputError(f"{what} {path} is {kind}, not a regular file; give a file path")
    above = next(d for d in path.resolve().parents if d.exists())
    if not (above.is_dir() and os.access(above, os.W_OK)):
        raise InputError(f"{what} {path}: cannot create files in {above}")


def write_figure(fig, out: Path, dpi: int, who: str = "--plot") -> None:  # noqa: ANN001 - a Figure
    """Save a matplotlib figure to ``out`` through :func:`write_staged` (a full disk leaves no
    truncated image) and close it."""
    import matplotlib.pyplot as plt

    def save(stage: Path) -> list[Path]:
        fig.savefig(stage / out.name, dpi=dpi)
        return [stage / out.name]

    try:
        write_staged([(who, out.parent, save)])
    finally:
        plt.close(fig)


def write_staged(jobs: list[StagedWrite]) -> list[Path]:
    """Run every writer into a hidden temporary folder beside its targets, then move the files
    into place, in the order the writers return them.

    Nothing is moved until every writer has succeeded and no target is a folder or is written
    twice, so a failure leaves nothing new behind (folders made for the targets are removed
    again). Returns the final paths.
    """
    made: list[Path] = []
    stages: list[Path] = []
    moves: dict[Path, tuple[Path, Path, str]] = {}  # resolved final -> (final, staged, who)
    done = False
    try:
        for who, folder, write in jobs:
            try:
                _make_folder(folder, made)
            except OSError as exc:
                raise InputError(f"{who}: cannot create the folder {folder} ({exc.strerror})") from None
            try:
                stage = Path(tempfile.mkdtemp(dir=folder, prefix=".pedsense-", suffix=".tmp"))
                stages.append(stage)
                written = write(stage)
            except OSError as exc:  # a full disk, a read-only folder: name what was asked for
                raise InputError(f"{who}: cannot write into {folder} "
                                 f"({exc.strerror or exc})") from None
            for staged in written:
                final = folder / staged.relative_to(stage)
                key = final.resolve()
                if key in moves:
                    raise InputError(f"{final} would be written by both {moves[key][2]} and {who}; "
                                     "choose distinct output paths")
                if final.is_dir():
                    raise InputError(f"{final} is a folder, where {who} writes a file")
                kind = not_a_regular_file(final)
                if kind is not None:  # os.replace would replace a device node or a FIFO
                    raise InputError(f"{final} is {kind}, where {who} writes a file")
                moves[key] = (final, staged, who)
        for final, staged, who in moves.values():
            try:
                os.replace(staged, final)
            except OSError as exc:
                raise InputError(f"{who}: cannot write {final} ({exc.strerror or exc})") from None
        done = True
    finally:
        for stage in stages:
            shutil.rmtree(stage, ignore_errors=True)
        if not done:
            for d in reversed(made):  # deepest first; only if still empty
                with contextlib.suppress(OSError):
                    d.rmdir()
    return [final for final, _, _ in moves.values()]


def _make_folder(folder: Path, made: list[Path]) -> None:
    """Create ``folder`` and any missing parents, recording those created in ``made``."""
    for d in reversed([d for d in (folder, *folder.parents) if not d.exists()]):
        d.mkdir()
        made.append(d)
