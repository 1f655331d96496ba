"""docs/python-api.md runs as written: its ```python blocks, in order, in one namespace.

The blocks assert the numbers the text states (against the paper, a closed form or the
value quoted), so a failing block means the text and the code have drifted apart.
Section 4 reads a real recording of the Oxford step-counter DataSet
(Oxford-step-counter/DataSet on GitHub, CC BY 4.0,
https://creativecommons.org/licenses/by/4.0/), unchanged, from ``/work/shared/recordings/``.
"""

from __future__ import annotations

import re
import traceback
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[1] / "docs" / "python-api.md"
#: The real recording the doc reads (by this absolute path, as the doc spells it).
OXFORD = Path("/work/shared/recordings/oxford-step-counter/validation/"
              "user1_hand_1506421989895.csv")

_FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def python_blocks(text: str) -> list[tuple[int, str]]:
    """Every ```python block of ``text`` as ``(first line number, code)``, in order."""
    return [(text.count("\n", 0, m.start(1)) + 1, m.group(1)) for m in _FENCE.finditer(text)]


def test_the_extractor_finds_blocks_in_order_and_ignores_other_fences():
    text = ("intro\n```python\na = 1\n```\n\n```bash\nls\n```\n"
            "```python\nb = a + 1\nc = 2\n```\n")
    assert python_blocks(text) == [(3, "a = 1\n"), (10, "b = a + 1\nc = 2\n")]


def test_the_doc_has_its_sections_and_the_attribution():
    text = DOC.read_text(encoding="utf-8")
    for n in range(1, 8):
        assert re.search(rf"^## {n}\. ", text, re.MULTILINE), f"section {n} is missing"
    assert "Oxford step-counter DataSet" in text and "CC BY 4.0" in text
    assert len(python_blocks(text)) >= 15


@pytest.mark.skipif(not OXFORD.is_file(), reason=f"{OXFORD} is not here")
def test_every_python_block_of_the_doc_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    # the doc's store lives in a temporary folder it makes itself; keep any default data
    # folder out of the user's home all the same
    monkeypatch.setenv("PEDSENSE_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.delenv("PEDSENSE_DB_URL", raising=False)
    monkeypatch.delenv("PEDSENSE_RAW_DIR", raising=False)
    namespace: dict[str, object] = {"__name__": "__python_api_doc__"}
    for line, code in python_blocks(DOC.read_text(encoding="utf-8")):
        try:
            # padded so that a traceback's line numbers are the doc's own
            exec(compile("\n" * (line - 1) + code, str(DOC), "exec"), namespace)  # noqa: S102
        except Exception:  # noqa: BLE001 - report which block, with its traceback
            pytest.fail(f"the block at {DOC.name} line {line} raised:\n{traceback.format_exc()}")
