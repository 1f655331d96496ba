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


def _version(value: bool) -> None:
    if value:
        from pedsense import __version__

        typer.echo(f"pedsense {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """Pedestrian-sensed footbridge monitoring: simulate, identify, ingest, reproduce the paper."""


def _register() -> None:
    # Imported for their side effect of adding commands to ``app``.
    import importlib

    for name in ("simulate", "identify", "inspect", "reproduce", "crowd", "validate"):
        try:
            importlib.import_module(f"pedsense.cli.{name}")
        except ModuleNotFoundError as exc:  # a command group not built yet
            if exc.name != f"pedsense.cli.{name}":
                raise


#: Image formats a ``--plot`` option writes (matplotlib's, chosen by the file's extension).
PLOT_FORMATS = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def check_plot_path(out) -> None:
    """One-line error for a ``--plot`` path that cannot be written, before any work is done."""
    from pathlib import Path

    from pedsense.errors import InputError

    out = Path(out)
    if out.suffix.lower() not in PLOT_FORMATS:
        raise InputError(f"--plot {out}: unsupported image format {out.suffix or '(none)'!r}; "
                         f"use one of {', '.join(PLOT_FORMATS)}")
    if out.is_dir():
        raise InputError(f"--plot {out} is a folder, not an image file")


def check_activity(activity: str | None) -> None:
    """One-line error for an ``--activity`` that is not one of the recordings' activities."""
    from pedsense.errors import InputError
    from pedsense.recordings.recording import ACTIVITIES

    if activity is not None and activity.strip().lower() not in ACTIVITIES:
        raise InputError(f"--activity must be {', '.join(ACTIVITIES[:-1])} or {ACTIVITIES[-1]}, "
                         f"got {activity!r}")


def fail(message: str) -> typer.Exit:
    """Print one error line and return the exit (``raise fail("...")``)."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code=2)


def run(argv: list[str] | None = None) -> int:
    """Run the CLI on ``argv`` and return the exit code (never raises for user errors).

    Usage errors exit 2 (click's convention); so does any :class:`PedsenseError`
    and any OS-level error (unreadable path, disk full), printed as one line.
    """
    try:
        # with standalone_mode=False click returns the code of a typer.Exit instead of raising
        rc = app(args=argv, prog_name="pedsense", standalone_mode=False)
    except PedsenseError as exc:
        typer.echo(f"error: {exc}", err=True)
        return 2
    except OSError as exc:
        typer.echo(f"error: {exc}", err=True)
        return 2
    except Exception as exc:
        # click's (or typer's vendored click's) usage errors, Exit and Abort, matched by
        # behaviour so that either packaging of click works
        if hasattr(exc, "exit_code"):
            if hasattr(exc, "format_message") and exc.format_message():
                # a usage error: one line naming the problem (and the command's --help)
                ctx = getattr(exc, "ctx", None)
                where = f" (see 'pedsense {ctx.command_path.split(' ', 1)[1]} --help')" if (
                    ctx is not None and " " in ctx.command_path) else " (see 'pedsense --help')"
                typer.echo(f"error: {exc.format_message()}{where}", err=True)
            elif hasattr(exc, "show"):
                exc.show()
            return int(exc.exit_code)
        if type(exc).__name__ == "Abort":
            typer.echo("aborted", err=True)
            return 1
        raise
    return rc if isinstance(rc, int) else 0


def main() -> None:
    """Console-script entry point."""
    sys.exit(run(sys.argv[1:]))


_register()
