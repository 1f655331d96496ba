"""pedsense: pedestrian-sensed indirect footbridge frequency identification.

Layers (data flows one way, lower layers never import higher ones)::

    model -> simulate -> signal -> crowd -> studies / cli
    recordings --^          store --^

``recordings`` holds the canonical :class:`~pedsense.recordings.Recording` and the phone
readers and imports no other layer: the simulator produces a ``Recording``, identification
reads one. ``store`` (the database) imports only ``model``; ``crowd``'s ingest pipeline and
status write to and read from it.
"""

from pedsense.errors import InputError, PedsenseError, RecordingError

__version__ = "0.1.0"

__all__ = ["InputError", "PedsenseError", "RecordingError", "__version__"]
