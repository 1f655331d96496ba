"""Exceptions that pedsense raises for problems a user can act on.

Every error the library raises on purpose derives from :class:`PedsenseError`.
The CLI turns any of them into a single line on stderr and exit code 2.
"""

from __future__ import annotations

from collections.abc import Mapping


def _alternatives(words: list[str]) -> str:
    """``a``, ``a or b``, ``a, b or c``."""
    return words[0] if len(words) == 1 else f"{', '.join(words[:-1])} or {words[-1]}"


class Parameter:
    """What a message tells the caller to set: a parameter of the function that says it
    (``column``), with the value or values it suggests (``format='csv'``,
    ``activity='walking', 'standing' or 'deck'``), or (``text``) the library's own words for
    something that is no parameter (``Recording.window(start_s, end_s)``, named ``window``).

    ``str()`` is the library's wording (``column=``, ``format='csv'``); :meth:`worded`, a
    caller's that has its own names for them (the CLI's flags: GUIDE §2, the library knows
    nothing of the command line).
    """

    __slots__ = ("name", "values", "text")

    def __init__(self, name: str, *values: object, text: str | None = None) -> None:
        self.name, self.values, self.text = name, values, text

    def __str__(self) -> str:
        if self.text is not None:
            return self.text
        if not self.values:
            return f"{self.name}="
        return f"{self.name}={_alternatives([repr(v) for v in self.values])}"

    def __repr__(self) -> str:
        args = [repr(self.name), *map(repr, self.values)]
        return f"Parameter({', '.join(args)}{'' if self.text is None else f', text={self.text!r}'})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Parameter) and (self.name, self.values, self.text) == (
            other.name, other.values, other.text)

    def __hash__(self) -> int:
        return hash((self.name, self.values, self.text))

    def __reduce__(self):  # noqa: ANN204 - pickling: with __slots__, through __init__
        return (_parameter, (self.name, self.values, self.text))

    def worded(self, names: Mapping[str, str]) -> str:
        """As ``names`` says it: ``names[str(self)]`` for a whole form (``{"use_metadata=False":
        "--no-metadata"}``), else ``names[self.name]`` followed by the values
        (``--format csv``, ``--activity walking, standing or deck``); the library's wording
        where ``names`` has neither."""
        whole = names.get(str(self))
        if whole is not None:
            return whole
        own = names.get(self.name)
        if own is None:
            return str(self)
        return own + (f" {_alternatives([str(v) for v in self.values])}" if self.values else "")


def _parameter(name: str, values: tuple[object, ...], text: str | None) -> Parameter:
    return Parameter(name, *values, text=text)


class Message(str):
    """A message or note that names :class:`Parameter` s: the text is the library's wording
    (``Message("x.csv: choose with ", Parameter("column"))`` is ``"x.csv: choose with
    column="``), ``parts`` what it was made of, so that a caller words it its own way
    (:meth:`worded`) without rewriting the text."""

    parts: tuple[object, ...]

    def __new__(cls, *parts: object) -> Message:
        self = super().__new__(cls, "".join(map(str, parts)))
        self.parts = parts
        return self

    def worded(self, names: Mapping[str, str]) -> str:
        """The text with each :class:`Parameter` as ``names`` says it (:meth:`Parameter.worded`)."""
        return "".join(p.worded(names) if isinstance(p, Parameter) else str(p)
                       for p in self.parts)


def worded(text: str, names: Mapping[str, str]) -> str:
    """``text`` with the parameters it names as ``names`` says them: a :class:`Message`'s
    (:meth:`Message.worded`), any other text unchanged."""
    return text.worded(names) if isinstance(text, Message) else str(text)


class PedsenseError(Exception):
    """Base class: a problem with the user's input or request, with an actionable message.

    A message that tells the caller what to set is a :class:`Message` (its parameters
    structured); :meth:`worded` says it with a caller's own names for them.
    """

    def worded(self, names: Mapping[str, str]) -> str:
        """The message with the parameters it names as ``names`` says them (the CLI passes
        its flags: ``{"column": "--column"}``); ``str(self)`` for a message that names none."""
        msg = self.args[0] if len(self.args) == 1 else None
        return worded(msg, names) if isinstance(msg, Message) else str(self)


class InputError(PedsenseError, ValueError):
    """Impossible parameters, invalid scenario files, or a request that cannot be met."""


class RecordingError(InputError):
    """A recording file that cannot be read or trusted (malformed, empty, broken clock, ...).

    The message names the file and the problem.
    """
