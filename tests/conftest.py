"""pytest configuration for the test folder, and the fixtures several test modules share."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from robias_console.paths import default_map_dir

# A script run by hand (coverage-guided fuzzing with the optional ``fuzz`` extra), not a test
# module: the doctest collector must not import it, since atheris is not a test dependency.
collect_ignore = ["atheris_fuzz.py"]


@pytest.fixture
def map_copy(tmp_path) -> Path:
    """A private copy of the IAS map folder (the test may write into it)."""
    dst = tmp_path / "ias"
    shutil.copytree(default_map_dir(), dst)
    return dst
