"""The layers of ``pedsense/__init__.py``'s docstring: no package imports a higher one."""

from __future__ import annotations

import ast
from pathlib import Path

import pedsense

SRC = Path(pedsense.__file__).parent

#: What each layer may import (besides itself and ``pedsense.errors``), as the package
#: docstring draws it.
ALLOWED = {
    "model": set(),
    "recordings": set(),
    "simulate": {"model", "recordings"},
    "signal": {"model", "recordings", "simulate"},
    "store": {"model"},
    "crowd": {"model", "recordings", "signal", "simulate", "store"},
    "studies": {"model", "recordings", "signal", "simulate", "crowd", "store"},
}


def _imported_layers(path: Path, package: str | None = None) -> set[str]:
    """The pedsense sub-packages a module imports, at the top or inside functions.

    ``package``: the dotted package the module lives in (by default from its place under
    SRC), against which relative imports (``from ..store import Store``) are resolved."""
    if package is None:
        package = ".".join(("pedsense", *path.relative_to(SRC).parent.parts))
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module or ""]
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
            if node.module:
                names = [".".join([*base, node.module])]
            else:  # from . import x, y: each name may be a sub-package
                names = [".".join([*base, a.name]) for a in node.names]
        for name in names:
            parts = name.split(".")
            if parts[0] == "pedsense" and len(parts) > 1:
                out.add(parts[1])
    return out


def test_every_layer_is_listed():
    packages = {p.name for p in SRC.iterdir() if (p / "__init__.py").exists()}
    assert packages - {"cli"} == set(ALLOWED)


def test_no_layer_imports_a_higher_one():
    bad = []
    for layer, allowed in ALLOWED.items():
        for path in sorted((SRC / layer).rglob("*.py")):
            for other in _imported_layers(path) - allowed - {layer, "errors"}:
                bad.append(f"{path.relative_to(SRC)} imports pedsense.{other}")
    assert bad == []


def test_the_checker_sees_imports_inside_functions(tmp_path):
    mod = tmp_path / "m.py"
    mod.write_text("def f():\n    from pedsense.store import Store\n    import pedsense.cli.x\n")
    assert _imported_layers(mod, "pedsense.model") == {"store", "cli"}


def test_the_checker_sees_relative_imports(tmp_path):
    """`from ..store import Store` in pedsense/model/x.py imports the store layer (the checker
    read only absolute imports; a relative one passed unseen)."""
    mod = tmp_path / "m.py"
    mod.write_text("from ..store import Store\nfrom .bridge import Footbridge\n"
                   "def f():\n    from .. import crowd\n")
    assert _imported_layers(mod, "pedsense.model") == {"store", "model", "crowd"}
    assert _imported_layers(mod, "pedsense.signal.sub") == {"signal"}
