"""Re-ingesting files already stored reads and identifies none of them: the store is asked
for their file hashes first. The hash each kind of task would store (a file, a zip member, an
export folder, a folder inside a zip) must be the one the store keys the recording by, or the
skip would silently miss (and the file be identified again) or, worse, hit a wrong one."""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

import pytest

import pedsense.crowd.pipeline as pipeline
from pedsense.crowd.pipeline import expand_paths, ingest_paths, raw_sha256
from pedsense.store import Store

from .conftest import FAST, write_variants

sys.path.insert(0, str(Path(__file__).parents[1] / "recordings"))
from recfixtures import phyphox_folder, walk  # noqa: E402


@pytest.fixture
def store(tmp_path):
    with Store(f"sqlite:///{tmp_path / 'm.db'}", raw_dir=tmp_path / "raw", durable=False) as s:
        s.add_bridge("B", span_m=33.0)
        s.add_bridge("Other", span_m=20.0)
        yield s


def _mixed_inputs(tmp_path, base_crowd) -> list[Path]:
    """Two CSVs, a zip of two more CSVs and an export folder, a phyphox export folder."""
    paths = write_variants(tmp_path / "recs", base_crowd, 4)
    z = tmp_path / "batch.zip"
    exp = phyphox_folder(tmp_path / "zipped-exp", walk(duration_s=12.0, seed=3))
    with zipfile.ZipFile(z, "w") as zf:
        for p in paths[2:]:
            zf.write(p, f"day1/{p.name}")
            zf.write(p.with_suffix(".json"), f"day1/{p.with_suffix('.json').name}")
        for f in sorted(exp.rglob("*")):
            if f.is_file():
                zf.write(f, f"day1/zipped-exp/{f.relative_to(exp)}")
    folder = phyphox_folder(tmp_path / "exp", walk(duration_s=12.0, seed=5))
    return [*paths[:2], z, folder]


def test_task_hashes_are_the_stored_file_hashes(tmp_path, base_crowd, store):
    inputs = _mixed_inputs(tmp_path, base_crowd)
    tasks = expand_paths(inputs, identify_options=FAST)
    kinds = {("data" if t.data is not None else "dir" if Path(t.path).is_dir() else "file")
             for t in tasks}
    assert kinds == {"data", "dir", "file"}
    rep = ingest_paths(store, "B", inputs, identify_options=FAST)
    assert rep.stored == len(tasks) == 6
    stored = {r.id: r.sha256 for r in store.recordings("B")}
    assert [stored[o.recording_id] for o in rep.outcomes] == [raw_sha256(t) for t in tasks]


def test_reingest_reads_nothing_stored_and_keeps_the_order(tmp_path, base_crowd, store,
                                                          monkeypatch):
    inputs = _mixed_inputs(tmp_path, base_crowd)
    first = ingest_paths(store, "B", inputs, identify_options=FAST)
    ids = [o.recording_id for o in first.outcomes]
    extra = write_variants(tmp_path / "new", base_crowd, 1, seed=9)[0]

    seen: list[str] = []
    real = pipeline.process_recording

    def spy(task):
        seen.append(task.name)
        return real(task)

    monkeypatch.setattr(pipeline, "process_recording", spy)
    totals: list[int] = []
    again = ingest_paths(store, "B", [inputs[0], extra, *inputs[1:]], identify_options=FAST,
                         progress=lambda stage, n: totals.append(n) if stage == "total" else None)
    assert seen == [str(extra)]  # only the new file was read and identified
    assert totals == [1]
    assert again.stored == 1 and again.duplicates == 6
    outs = again.outcomes
    assert [o.recording_id for o in outs[:1] + outs[2:]] == ids
    assert outs[1].created and outs[1].name == str(extra)
    assert all("already ingested (recording" in o.message for o in outs[:1] + outs[2:])
    # another bridge does not count: the same files are new there
    seen.clear()
    other = ingest_paths(store, "Other", inputs[:1], identify_options=FAST)
    assert seen == [str(inputs[0])] and other.stored == 1


def test_only_stored_files_and_non_recordings_is_no_error(tmp_path, base_crowd, store):
    """A folder whose recordings are all stored and whose other file is a note: the note is
    skipped as before, the rest found stored; not "no recordings found"."""
    paths = write_variants(tmp_path / "recs", base_crowd, 2)
    assert ingest_paths(store, "B", paths, identify_options=FAST).stored == 2
    (tmp_path / "recs" / "notes.txt").write_text("walked twice, windy\n")
    rep = ingest_paths(store, "B", [tmp_path / "recs"], identify_options=FAST)
    assert (rep.stored, rep.duplicates, len(rep.skipped)) == (0, 2, 1)


def test_nothing_new_needs_no_scheduler(tmp_path, base_crowd, store):
    """A re-run with every file stored has nothing to send: it must not try the cluster (here
    an address where no scheduler listens, which would fail after the connect timeout)."""
    paths = write_variants(tmp_path / "recs", base_crowd, 2)
    assert ingest_paths(store, "B", paths, identify_options=FAST).stored == 2
    rep = ingest_paths(store, "B", paths, identify_options=FAST,
                       scheduler="tcp://127.0.0.1:9")
    assert (rep.stored, rep.duplicates) == (0, 2)
