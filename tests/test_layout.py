"""The layout rule (DESIGN 3), read from the source: which package may import which.

``core`` imports neither ``sim`` nor ``robias_console``; ``sim`` never imports
``robias_console``; the console (``robias_console/tui``) and the recording
(``robias_console/recording``) import nothing from ``sim``: they share the cycle record of
:mod:`robias_console.record` and the plain truth of :mod:`core.truth` instead. Every
``import`` statement counts, at module level or inside a function.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

RULES = [
    ("core", ("sim", "robias_console")),
    ("sim", ("robias_console",)),
    ("robias_console/tui", ("sim",)),
    ("robias_console/recording", ("sim",)),
]


def imported_modules(source: str, module: str) -> list[tuple[int, str]]:
    """``(line, dotted name)`` of every module the source imports; ``module`` is the dotted
    name of the file itself, for relative imports.

    >>> imported_modules("import os.path\\nfrom . import codec\\n", "pkg.sub.mod")
    [(1, 'os.path'), (2, 'pkg.sub.codec')]
    """
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")[:-node.level]
                names = [".".join(base + ([node.module] if node.module else []))]
                if not node.module:
                    names = [".".join(base + [a.name]) for a in node.names]
            else:
                names = [node.module or ""]
            found.extend((node.lineno, n) for n in names)
    return sorted(found)


def violations(folder: str, forbidden: tuple[str, ...], root: Path = ROOT) -> list[str]:
    """``path:line: imports NAME`` for every import of a forbidden package under ``folder``."""
    out = []
    files = sorted((root / folder).rglob("*.py"))
    assert files, f"{folder}: no Python files found"
    for path in files:
        rel = path.relative_to(root)
        module = ".".join(rel.with_suffix("").parts)
        for line, name in imported_modules(path.read_text(encoding="utf-8"), module):
            top = name.split(".")[0]
            if top in forbidden:
                out.append(f"{rel}:{line}: imports {name}")
    return out


@pytest.mark.parametrize(("folder", "forbidden"), RULES, ids=[r[0] for r in RULES])
def test_a_package_imports_only_what_the_layout_rule_allows(folder, forbidden):
    assert violations(folder, forbidden) == []


def test_the_scan_finds_an_import_hidden_in_a_function(tmp_path):
    pkg = tmp_path / "robias_console" / "tui"
    pkg.mkdir(parents=True)
    (pkg / "widget.py").write_text("import math\n\ndef f():\n    from sim.sensors import X\n")
    assert violations("robias_console/tui", ("sim",), tmp_path) == [
        "robias_console/tui/widget.py:4: imports sim.sensors"]
