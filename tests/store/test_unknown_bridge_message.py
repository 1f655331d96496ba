"""An unknown bridge: the store's message says how to add it in its own terms
(``add_bridge``), the CLI's with the command (GUIDE §2: the library knows nothing of the
CLI; it used to say ``pedsense bridge add 'X' --span M`` to a Python caller)."""

from __future__ import annotations

import pytest

from pedsense.store import Store, UnknownBridgeError


def test_the_store_names_add_bridge_not_the_cli(tmp_path):
    with Store(f"sqlite:///{tmp_path / 'm.db'}", raw_dir=tmp_path / "raw", durable=False) as s:
        s.add_bridge("Millbrook", 33.0)
        for call in (lambda: s.get_bridge("Nope"), lambda: s.recordings("Nope"),
                     lambda: s.update_bridge("Nope", span_m=30.0),
                     lambda: s.remove_bridge("Nope")):
            with pytest.raises(UnknownBridgeError) as info:
                call()
            msg = str(info.value)
            assert "--" not in msg and "pedsense bridge" not in msg, msg
            assert msg == ("unknown bridge 'Nope' (known: Millbrook); add it with "
                           "add_bridge('Nope', span_m=...)")
            assert info.value.bridge == "Nope"
            assert info.value.summary == "unknown bridge 'Nope' (known: Millbrook)"


def test_the_cli_says_the_command_in_one_line(tmp_path, run_cli):
    db = f"sqlite:///{tmp_path / 'm.db'}"
    assert run_cli("bridge", "add", "B", "--span", "33", "--db", db).code == 0
    for args in (("bridge", "recordings", "Nope"), ("bridge", "status", "Nope"),
                 ("bridge", "remove-recordings", "Nope", "1"),
                 ("bridge", "set", "Nope", "--notes", "x"),
                 ("ingest", str(tmp_path), "--bridge", "Nope")):
        res = run_cli(*args, "--db", db)
        assert res.code == 2, (args, res.out, res.err)
        assert res.err.strip() == ("error: unknown bridge 'Nope' (known: B); add it with: "
                                   "pedsense bridge add 'Nope' --span M"), (args, res.err)
