"""Exceptions that pedsense raises for problems a user can act on.

Every error the library raises on purpose derives from :class:`PedsenseError`.
The CLI turns any of them into a single line on stderr and exit code 2.
"""

from __future__ import annotations


class PedsenseError(Exception):
    """Base class: a problem with the user's input or request, with an actionable message."""


class InputError(PedsenseError, ValueError):
    """Impossible parameters, invalid scenario files, or a request that cannot be met."""


class RecordingError(InputError):
    """A recording file that cannot be read or trusted (malformed, empty, broken clock, ...).

    The message names the file and the problem.
    """
