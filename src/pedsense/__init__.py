"""pedsense: pedestrian-sensed indirect footbridge frequency identification.

Layers (data flows one way, lower layers never import higher ones)::

    model -> simulate -> signal -> crowd -> studies / cli
    recordings --^          store --^

``recordings`` holds the canonical :class:`~pedsense.recordings.Recording` and the phone
readers and imports no other layer: the simulator produces a ``Recording``, identification
reads one. ``store`` (the database) imports only ``model``; ``crowd``'s ingest pipeline and
status write to and read from it.

Where to start: ``pedsense.model.Footbridge`` (the FE bridge), ``pedsense.simulate.simulate``
(a scenario to what each phone records), ``pedsense.recordings.read_recording`` (a phone file
to a ``Recording``), ``pedsense.signal.identify`` (a ``Recording`` to bridge frequencies),
``pedsense.crowd.consensus`` (many crossings to one bridge's modes) and ``pedsense.store.Store``
(the monitoring database). ``docs/python-api.md`` walks through all of them; the command line
is ``pedsense --help``.
"""

from pedsense.errors import InputError, PedsenseError, RecordingError

__version__ = "0.1.0"

__all__ = ["InputError", "PedsenseError", "RecordingError", "__version__"]
