"""Recordings: the :class:`Recording` type, phone-file readers, vertical extraction, timing."""

from pedsense.recordings.recording import Recording

__all__ = ["Recording"]
