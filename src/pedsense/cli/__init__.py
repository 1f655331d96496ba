"""The ``pedsense`` command line: one typer app, thin.

Each sub-module registers its commands on :data:`app`; none of them computes
physics. Library errors (:class:`pedsense.errors.PedsenseError`) become one line
on stderr and exit code 2.
"""

from __future__ import annotations

import sys

import typer

from pedsense.errors import PedsenseError

app = typer.Typer(
    name="pedsense",
    help="Pedestrian-sensed footbridge monitoring: simulate, identify, ingest, reproduce the paper.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _register() -> None:
    # Imported for their side effect of adding commands to ``app``.
    import importlib

    for name in ("simulate", "identify", "inspect", "reproduce", "crowd"):
        try:
            importlib.import_module(f"pedsense.cli.{name}")
        except ModuleNotFoundError as exc:  # a command group not built yet
            if exc.name != f"pedsense.cli.{name}":
                raise


_register()


def fail(message: str) -> typer.Exit:
    """Print one error line and return the exit (``raise fail("...")``)."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code=2)


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except PedsenseError as exc:
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except (OSError, MemoryError) as exc:  # unreadable path, disk full, ...
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
