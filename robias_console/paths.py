"""Where the embedded maps live, in a source tree and in an installed wheel."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
DEFAULT_MAP = "ias"


def maps_root() -> Path:
    """The folder holding the shipped maps.

    In order: ``./maps`` when the working directory has one, the copy shipped inside the
    wheel (``robias_console/_data/maps``), the source tree's ``maps/`` beside the package.
    """
    for candidate in (Path.cwd() / "maps", _PACKAGE / "_data" / "maps", _PACKAGE.parent / "maps"):
        if (candidate / DEFAULT_MAP).is_dir():
            return candidate
    return _PACKAGE.parent / "maps"


def default_map_dir() -> Path:
    """The IAS second floor: ``Ias.wld``, ``interpoints.txt`` and ``scenarios/``."""
    return maps_root() / DEFAULT_MAP


def world_file(map_dir: Path) -> Path:
    """The ``.wld`` file of a map folder (the only one, or ``Ias.wld``)."""
    walds = sorted(map_dir.glob("*.wld"))
    if len(walds) == 1:
        return walds[0]
    return map_dir / "Ias.wld"


def interpoints_file(map_dir: Path) -> Path:
    return map_dir / "interpoints.txt"
