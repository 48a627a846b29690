"""``robias export ros-map``: a PGM + YAML that ``map_server`` reads, read back here with
Pillow and PyYAML and compared cell by cell with a rasterisation of the world done
independently (every cell centre's distance to every segment, by ``core.geometry``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image
from typer.testing import CliRunner

from core.geometry import closest_on_segments
from core.world import parse_world
from robias_console.cli import app

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "maps" / "ias"
runner = CliRunner()
REQUIRED = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"}


def export(tmp_path: Path, *args: str) -> tuple[dict, np.ndarray, Path]:
    r = runner.invoke(app, ["export", "ros-map", "--out", str(tmp_path), *args])
    assert r.exit_code == 0, r.output
    meta = yaml.safe_load((tmp_path / "Ias.yaml").read_text())
    image = Image.open(tmp_path / meta["image"])  # relative to the YAML, as map_server does
    assert image.format == "PPM" and image.mode == "L"  # Pillow reads P5 PGM as PPM, mode L
    return meta, np.asarray(image), tmp_path / meta["image"]


def occupancy_as_map_server_reads_it(pixels: np.ndarray, meta: dict) -> np.ndarray:
    """map_server's trinary rule: p = (255 - v) / 255 with negate 0."""
    p = (255 - pixels.astype(float)) / 255.0
    if meta["negate"]:
        p = pixels.astype(float) / 255.0
    out = np.full(pixels.shape, -1, dtype=int)
    out[p > meta["occupied_thresh"]] = 100
    out[p < meta["free_thresh"]] = 0
    return out


def rasterise(world, res: float, rows: int, cols: int, origin) -> np.ndarray:
    """Occupied where a cell centre is within half a cell of a segment; row 0 at the top."""
    ys = origin[1] + (rows - np.arange(rows) - 0.5) * res
    xs = origin[0] + (np.arange(cols) + 0.5) * res
    X, Y = np.meshgrid(xs, ys)
    occ = np.zeros((rows, cols), dtype=bool)
    segs = world.segments
    lo, hi = segs[:, [1, 3]].min(axis=1), segs[:, [1, 3]].max(axis=1)
    for r0 in range(0, rows, 16):  # bands of rows, each against the segments near it
        band_y = ys[r0:r0 + 16]
        near = (hi >= band_y.min() - res) & (lo <= band_y.max() + res)
        if not near.any():
            continue
        d, _, _ = closest_on_segments(X[r0:r0 + 16].ravel(), Y[r0:r0 + 16].ravel(), segs[near])
        occ[r0:r0 + 16] = (d <= res / 2 * (1 + 1e-6)).any(axis=1).reshape(-1, cols)
    out = np.where(occ, 100, 0)
    out[((Y > world.height + 1e-9) | (X > world.width + 1e-9)) & (out == 0)] = -1
    return out


@pytest.fixture(scope="module")
def world():
    return parse_world((MAP / "Ias.wld").read_text())


@pytest.fixture(scope="module")
def default_export(tmp_path_factory):
    return export(tmp_path_factory.mktemp("ros"))


def test_export_ros_map_yaml_has_every_map_server_field(default_export):
    meta, pixels, _ = default_export
    assert REQUIRED <= set(meta)
    assert meta["resolution"] == 0.05 and meta["origin"] == [0.0, 0.0, 0.0]
    assert meta["mode"] == "trinary" and meta["negate"] == 0
    assert pixels.shape == (600, 744)  # 30 m x 37.2 m at 5 cm


def test_export_ros_map_matches_an_independent_rasterisation_cell_by_cell(default_export, world):
    meta, pixels, _ = default_export
    got = occupancy_as_map_server_reads_it(pixels, meta)
    want = rasterise(world, meta["resolution"], *pixels.shape, meta["origin"])
    assert np.array_equal(got, want), f"{(got != want).sum()} cells differ"


def test_export_ros_map_first_image_row_is_the_top_of_the_map(default_export):
    meta, pixels, _ = default_export
    occ = occupancy_as_map_server_reads_it(pixels, meta)
    res = meta["resolution"]

    def cell(x: float, y: float) -> int:  # map_server: row = rows - 1 - floor(y / res)
        return occ[pixels.shape[0] - 1 - int(y // res), int(x // res)]

    assert cell(5.0, 8.41) == 100     # the corridor's south wall, y = 8.4
    assert cell(5.0, 9.6) == 0        # the corridor's centre line
    assert cell(5.0, 30.0 - 8.41) == 0  # where the wall would be if the image were flipped


def test_export_ros_map_at_a_resolution_that_does_not_divide_the_world(tmp_path, world):
    meta, pixels, _ = export(tmp_path, "--resolution", "0.07")
    assert pixels.shape == (429, 532)  # ceil(30 / 0.07), ceil(37.2 / 0.07)
    got = occupancy_as_map_server_reads_it(pixels, meta)
    assert np.array_equal(got, rasterise(world, 0.07, *pixels.shape, meta["origin"]))
    # the last column reaches past the world's east border, whose wall marks it
    assert (got[:, -1] == 100).all()


def test_export_ros_map_into_a_missing_folder_exits_2(tmp_path):
    r = runner.invoke(app, ["export", "ros-map", "--out", str(tmp_path / "nowhere")])
    assert r.exit_code == 2
    assert "no such folder" in r.output
