"""The ``pedsense`` command line: one typer app, thin.

Each sub-module registers its commands on :data:`app`; none of them computes
physics. Library errors (:class:`pedsense.errors.PedsenseError`) become one line
on stderr and exit code 2.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import typing
import warnings
from pathlib import Path

import typer
from typer.core import TyperCommand, TyperGroup

from pedsense.errors import PedsenseError


def _tidy_help(params: list) -> list:
    """Metavars that say what an option takes (typer's defaults do not, in some versions).

    A flag takes no value, so it shows none (typer shows ``<bool>``, yet ``--json true`` is
    refused); an option taking several values shows one name per value (``FLOAT FLOAT``, or
    the metavar the option sets, e.g. ``LO HI``), not typer's ``<float,float>...``.
    """
    for p in params:
        if getattr(p, "param_type_name", "") != "option" or p.metavar is not None:
            continue
        if getattr(p, "is_flag", False) or getattr(p, "count", False):
            p.metavar = ""
        elif p.nargs > 1:
            types = getattr(p.type, "types", None) or [p.type] * p.nargs
            p.metavar = " ".join(getattr(t, "name", "value").upper() for t in types)
    return params


def _split_comma_values(params: list, args: list[str]) -> list[str]:
    """``--band 1,10`` and ``--band=1,10`` as ``--band 1 10``, for options taking several values.

    Only a value with as many comma-separated parts as the option takes values is split; any
    other form reaches the parser unchanged (and gets its usual error).
    """
    multi = {name: p.nargs for p in params
             if getattr(p, "param_type_name", "") == "option" and p.nargs > 1
             for name in p.opts}
    if not multi:
        return args
    out: list[str] = []
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--":
            out += args[i:]
            break
        name, eq, value = a.partition("=")
        if eq and name in multi and value.count(",") == multi[name] - 1:
            out += [name, *value.split(",")]
        elif a in multi and i + 1 < len(args) and args[i + 1].count(",") == multi[a] - 1:
            out += [a, *args[i + 1].split(",")]
            i += 1
        else:
            out.append(a)
        i += 1
    return out


def _is_path_param(p) -> bool:  # noqa: ANN001 - a click/typer parameter
    """Whether a parameter takes a file-system path (annotated ``Path`` or ``Path | None``)."""
    ann = getattr(getattr(p, "type_descriptor", None), "annotation", None)
    if ann is not None:
        return ann is Path or Path in typing.get_args(ann)
    return type(getattr(p, "type", None)).__name__ == "Path"


def _path_values(params: list, args: list[str]) -> list[tuple[str, object, str]]:
    """The values given to path-valued options, as (option as typed, parameter, value), and,
    when the command takes a path argument, its positional values (``"a file argument"``,
    ``None``, value), in the order given."""
    opts = {name: p for p in params if getattr(p, "param_type_name", "") == "option"
            for name in p.opts}
    path_args = any(_is_path_param(p) for p in params
                    if getattr(p, "param_type_name", "") == "argument")
    found: list[tuple[str, object, str]] = []
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--":
            if path_args:
                found += [("a file argument", None, v) for v in args[i + 1:]]
            break
        name, eq, value = a.partition("=")
        p = opts.get(name if eq else a)
        if p is not None and not getattr(p, "is_flag", False):
            if eq:
                if _is_path_param(p):
                    found.append((name, p, value))
            else:
                n = max(int(getattr(p, "nargs", 1) or 1), 1)
                if _is_path_param(p):
                    found += [(a, p, v) for v in args[i + 1:i + 1 + n]]
                i += n
        elif path_args and not a.startswith("-"):
            found.append(("a file argument", None, a))
        i += 1
    return found


def _empty_path(values: list[tuple[str, object, str]]) -> str | None:
    """The option (or ``"a file argument"``) given an empty path (``--out ""``, ``--out=``, a
    ``""`` file argument), or ``None``: typer turns "" into ``Path(".")``, the current folder,
    which the user never meant. ``values`` as :func:`_path_values` returns them."""
    return next((which for which, _, value in values if value == ""), None)


def _file_typed_as_folder(values: list[tuple[str, object, str]]) -> str | None:
    """A one-line message for a path typed with a trailing separator (``rec.csv/``) that names
    an existing file, or ``None``: typer's ``Path`` drops the separator and the file was read,
    where the shell and the OS refuse it (``Not a directory``). ``values`` as
    :func:`_path_values` returns them."""
    from pedsense.cli._files import SEPARATORS

    for which, param, value in values:
        bare = value.rstrip("".join(SEPARATORS))
        if value.endswith(SEPARATORS) and bare and not os.path.isdir(value) and os.path.lexists(bare):
            option = "" if param is None else f"{which} "
            return (f"{option}{value} ends in {value[-1]!r}, which names a folder, but {bare} "
                    f"is a file")
    return None


class PedsenseCommand(TyperCommand):
    """Every pedsense command: help that shows what each option takes (:func:`_tidy_help`),
    ``LO,HI`` accepted wherever ``LO HI`` is (:func:`_split_comma_values`), an empty
    path refused (:func:`_empty_path`), a file typed as a folder refused
    (:func:`_file_typed_as_folder`), and path options kept as typed (see
    :data:`pedsense.cli._files.TYPED_PATHS`)."""

    def get_params(self, ctx):  # noqa: ANN001, ANN201 - click's signature
        return _tidy_help(super().get_params(ctx))

    def parse_args(self, ctx, args):  # noqa: ANN001, ANN201 - click's signature
        from pedsense.cli._files import TYPED_PATHS

        args = _split_comma_values(self.params, list(args))
        values = _path_values(self.params, args)
        which = _empty_path(values)
        if which is not None:
            raise PedsenseError(f"{which} is an empty path; give a file or folder name")
        typed_as_folder = _file_typed_as_folder(values)
        if typed_as_folder is not None:
            raise PedsenseError(typed_as_folder)
        # as typed: check_output_file refuses an output file spelt as a folder ("out/")
        TYPED_PATHS.set({spelling: value for _, p, value in values if p is not None
                         for spelling in p.opts})
        with _usage_errors_of(ctx):
            return super().parse_args(ctx, args)


class PedsenseGroup(TyperGroup):
    """A pedsense command group (``pedsense``, ``pedsense bridge``): help as for commands."""

    def get_params(self, ctx):  # noqa: ANN001, ANN201 - click's signature
        return _tidy_help(super().get_params(ctx))

    def parse_args(self, ctx, args):  # noqa: ANN001, ANN201 - click's signature
        with _usage_errors_of(ctx):
            return super().parse_args(ctx, args)


@contextlib.contextmanager
def _usage_errors_of(ctx):  # noqa: ANN001, ANN202 - a click context
    """Tie a usage error raised while parsing a command's arguments to that command.

    click's parser raises some usage errors (an option given without its value: ``--count``
    at the end, ``--band 1,2,3``) with no context, and :func:`run` then pointed at
    ``pedsense --help`` instead of the command's own help.
    """
    try:
        yield
    except Exception as exc:
        if hasattr(exc, "exit_code") and hasattr(exc, "ctx") and exc.ctx is None:
            exc.ctx = ctx
        raise


class PedsenseTyper(typer.Typer):
    """A typer app whose groups and commands are :class:`PedsenseGroup` / :class:`PedsenseCommand`."""

    def __init__(self, *args, **kwargs) -> None:  # noqa: ANN002, ANN003 - typer's signature
        kwargs.setdefault("cls", PedsenseGroup)
        super().__init__(*args, **kwargs)

    def command(self, *args, **kwargs):  # noqa: ANN002, ANN003, ANN201 - typer's signature
        kwargs.setdefault("cls", PedsenseCommand)
        return super().command(*args, **kwargs)


app = PedsenseTyper(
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

    for name in ("simulate", "identify", "inspect", "reproduce", "bridge", "bridge_status",
                 "ingest", "validate"):
        importlib.import_module(f"pedsense.cli.{name}")


#: Image formats a ``--plot`` option writes (matplotlib's, chosen by the file's extension).
PLOT_FORMATS = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def check_plot_path(out) -> None:
    """One-line error for a ``--plot`` path that cannot be written, before any work is done:
    the checks of every output file (:func:`pedsense.cli._files.check_output_file`), then the
    image format."""
    from pathlib import Path

    from pedsense.cli._files import check_output_file
    from pedsense.errors import InputError

    out = Path(out)
    check_output_file("--plot", out)
    if out.suffix.lower() not in PLOT_FORMATS:
        raise InputError(f"--plot {out}: unsupported image format {out.suffix or '(none)'!r}; "
                         f"use one of {', '.join(PLOT_FORMATS)}")


#: Local worker processes per core that ``--workers`` may ask for (the work is CPU-bound: more
#: only costs memory; 100 000 had started hundreds of processes that never finished).
MAX_WORKERS_PER_CORE = 4


def check_workers(workers: int | None) -> None:
    """One-line error for a ``--workers`` below 1 or above :data:`MAX_WORKERS_PER_CORE` per core."""
    import os

    from pedsense.errors import InputError

    if workers is None:
        return
    top = MAX_WORKERS_PER_CORE * max(1, os.cpu_count() or 1)
    if not 1 <= workers <= top:
        raise InputError(f"--workers must be between 1 and {top} ({MAX_WORKERS_PER_CORE} per "
                         f"core on this machine), got {workers}")


def check_activity(activity: str | None) -> None:
    """One-line error for an ``--activity`` that is not one of the recordings' activities."""
    from pedsense.errors import InputError
    from pedsense.recordings.recording import ACTIVITIES

    if activity is not None and activity.strip().lower() not in ACTIVITIES:
        raise InputError(f"--activity must be {', '.join(ACTIVITIES[:-1])} or {ACTIVITIES[-1]}, "
                         f"got {activity!r}")


#: How the command line says what the library's messages and notes tell a caller to set or
#: use (:class:`pedsense.errors.Parameter`: the library writes ``column=``, ``format='csv'``,
#: ``use_metadata=False``, ``span_m=``, ``Recording.window(start_s, end_s)``, its crowd layer
#: ``pedsense.crowd.ingest_paths, bridge_status``): its flags and commands (GUIDE §2).
FLAGS: dict[str, str] = {
    "column": "--column",
    "format": "--format",
    "activity": "--activity",
    "window": "--window",
    "use_metadata=False": "--no-metadata",
    "speed_mps": "--speed",
    "span_m": "--span",
    "pedestrian_mass_kg": "--pedestrian-mass",
    "position_m": "--position",
    "bridge_mass_per_length_kgm": "--bridge-mass-per-length",
    "crowd": "pedsense ingest, bridge status",
}


def in_flags(text: str, flags: typing.Mapping[str, str] = FLAGS) -> str:
    """A library note (or message) with the parameters it names as this command's flags
    (:func:`pedsense.errors.worded`); text that names none, unchanged."""
    from pedsense.errors import worded

    return worded(text, flags)


@contextlib.contextmanager
def flags_in_errors(flags: typing.Mapping[str, str] = FLAGS):  # noqa: ANN201 - a context manager
    """``with flags_in_errors():`` a library error raised inside that tells the caller what to
    set (``choose with column=``) says it with this command's flags (``choose with --column``),
    still one line; ``flags``: another command's, or another option's (``--baseline-column``)."""
    try:
        yield
    except PedsenseError as exc:
        text = exc.worded(flags)
        if text != str(exc):
            exc.args = (text,)
        raise


def progress_bar(*columns, console, transient: bool = True, disable: bool = False):  # noqa: ANN001, ANN201
    """A rich progress bar on ``console`` that is drawn only when the console is a terminal.

    Redirected to a file or a pipe, a bar cannot redraw itself: rich would leave its last
    frame (or, when transient, a blank line) in the output, ahead of an error message.
    """
    from rich.progress import Progress

    return Progress(*columns, console=console, transient=transient,
                    disable=disable or not console.is_terminal)


def check_position(position: float | None, span: float | None) -> None:
    """One-line error for a ``--position`` off the span: from the left support, 0 to ``--span``.

    An input check, not physics: positions are measured from the left support, so a negative
    one is off any span, and one beyond ``--span`` off that span. (A span held in the
    recording's metadata is not known here.)
    """
    from pedsense.errors import InputError

    if position is None:
        return
    if span is not None and span > 0 and not 0.0 <= position <= span:
        raise InputError(f"--position must lie on the span (0 to {span:g} m from the left "
                         f"support), got {position:g}")
    if not position >= 0.0:
        raise InputError(f"--position must lie on the span (0 m or more from the left support), "
                         f"got {position:g}")


def json_text(obj: object, indent: int = 2, _level: int = 0) -> str:
    """``obj`` as indented JSON with every list of scalars on one line (``[3, 17, 42]``).

    ``json.dumps(indent=2)`` puts each element on its own line: a recording-id list of 200
    ids took 200 lines of ``bridge status --json``, a CI two. The text parses to what
    ``json.dumps`` gives (a year of 312 recordings: 99 KB instead of 113 KB; the bulk is the
    per-window comparisons)."""
    pad, inner = " " * (indent * _level), " " * (indent * (_level + 1))
    if isinstance(obj, dict) and obj:
        items = [f"{inner}{json.dumps(str(k))}: {json_text(v, indent, _level + 1)}"
                 for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list | tuple) and any(isinstance(v, dict | list | tuple) for v in obj):
        items = [inner + json_text(v, indent, _level + 1) for v in obj]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(obj)


def fail(message: str) -> typer.Exit:
    """Print one error line and return the exit (``raise fail("...")``)."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code=2)


def run(argv: list[str] | None = None) -> int:
    """Run the CLI on ``argv`` and return the exit code (never raises for user errors).

    Usage errors exit 2 (click's convention); so does any :class:`PedsenseError`
    and any OS-level error (unreadable path, disk full), printed as one line. numpy's
    RuntimeWarnings are not printed (the worker processes of ``--workers`` inherit the filter).
    """
    try:
        # numpy's RuntimeWarnings (an overflow on absurd input, say) are no message a user can
        # act on, and they broke the one-line error rule: the library checks what it computes
        # and raises a PedsenseError naming the problem
        with warnings.catch_warnings():
            # numpy's floating-point warnings only (SQLAlchemy's SAWarning is a RuntimeWarning too)
            warnings.filterwarnings("ignore", category=RuntimeWarning,
                                    message=r"(overflow|invalid value|divide by zero|underflow) "
                                            r"encountered|Mean of empty slice|Degrees of freedom")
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


def _terminated(signum, frame) -> None:  # noqa: ANN001 - signal's handler signature
    """SIGTERM (``kill``, ``timeout``, a cancelled CI job) as Ctrl-C: unwinds through the
    ``finally`` blocks that remove staged output, where the default handler ends at once."""
    raise KeyboardInterrupt


def main() -> None:
    """Console-script entry point."""
    import signal

    signal.signal(signal.SIGTERM, _terminated)
    sys.exit(run(sys.argv[1:]))


_register()
