"""Subprocess worker for the concurrency and crash tests (run as a script).

Usage: python ingest_worker.py SPEC_JSON

SPEC keys: ``url``, ``raw_dir``, ``bridge``, ``items`` (list of make_item numbers),
``mode`` (``"single"``: one ingest call per item; ``"many"``: ingest_many in
chunks of ``chunk``; ``"crash"``: SIGKILL itself between the recording rows and
the peak rows of the first ingest), ``ready`` and ``go`` (barrier files: write
``ready``, wait for ``go``), ``out`` (JSON results file).
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from store_testdata import make_item  # noqa: E402

import pedsense.store.store as store_mod  # noqa: E402
from pedsense.store import DuplicateBridgeError, Store  # noqa: E402


def main() -> None:
    spec = json.loads(sys.argv[1])
    Path(spec["ready"]).write_text("ready")
    deadline = time.monotonic() + 60
    while not Path(spec["go"]).exists():
        if time.monotonic() > deadline:
            raise SystemExit("never got the go signal")
        time.sleep(0.005)
    store = Store(spec["url"], raw_dir=spec["raw_dir"])
    if spec.get("ensure_bridge"):
        try:
            store.add_bridge(spec["bridge"], 33.0)
        except DuplicateBridgeError:
            pass
    items = [make_item(i) for i in spec["items"]]
    mode = spec["mode"]
    results = []
    if mode == "crash":
        real = store_mod._insert_peaks

        def die(conn, rows):  # noqa: ANN001
            os.kill(os.getpid(), signal.SIGKILL)
            real(conn, rows)

        store_mod._insert_peaks = die
        store.ingest_many(spec["bridge"], items)
        raise SystemExit("should have been killed")
    if mode == "single":
        for it in items:
            results.append(store.ingest(spec["bridge"], it.raw, info=it.info, peaks=it.peaks))
    else:
        n = spec.get("chunk", 10)
        for k in range(0, len(items), n):
            results.extend(store.ingest_many(spec["bridge"], items[k : k + n]))
    store.close()
    out = [[r.recording_id, r.created, r.sha256] for r in results]
    Path(spec["out"]).write_text(json.dumps(out))


if __name__ == "__main__":
    main()
