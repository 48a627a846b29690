"""``robias export aria``: the IAS floor as an ARIA ``.map`` that MobileSim/AMRISim loads.

The file is read back here by a reader written from ARIA's own format description
(``ArMap.cpp``: intro line, ``KEY: values`` metadata, ``Cairn: TYPE X Y TH "DESC" ICON
"LABEL" [X1 Y1 X2 Y2]``, then ``LINES`` of four integers and ``DATA`` of two), not by our
parser, and compared with the world and waypoint files.
"""

from __future__ import annotations

import shlex
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from core.interpoints import parse_interpoints
from core.world import parse_world
from robias_console.cli import app

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "maps" / "ias"
runner = CliRunner()


def read_aria(text: str) -> dict:
    """A minimal ARIA map reader after the format's ABNF: metadata, cairns, lines, points."""
    rows = [r for r in text.split("\n") if r.strip()]
    assert rows[0] == "2D-Map"
    meta: dict[str, list[str]] = {}
    cairns: list[list[str]] = []
    lines: list[tuple[int, ...]] = []
    points: list[tuple[int, ...]] = []
    section = None
    for r in rows[1:]:
        if r in ("LINES", "DATA"):
            section = r
        elif section == "LINES":
            lines.append(tuple(int(v) for v in r.split()))
            assert len(lines[-1]) == 4
        elif section == "DATA":
            points.append(tuple(int(v) for v in r.split()))
        else:
            key, _, rest = r.partition(": ")
            if key == "Cairn":
                cairns.append(shlex.split(rest))
            else:
                meta[key] = rest.split()
    return {"meta": meta, "cairns": cairns, "lines": lines, "points": points}


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("aria") / "ias.map"
    r = runner.invoke(app, ["export", "aria", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert f"wrote {out}" in r.stdout
    return read_aria(out.read_text(encoding="ascii"))


@pytest.fixture(scope="module")
def world():
    return parse_world((MAP / "Ias.wld").read_text())


def _mm(rows: np.ndarray) -> list[tuple[int, ...]]:
    return [tuple(int(round(v * 1000)) for v in r) for r in rows]


def test_export_aria_lines_are_the_walls_the_sensors_see(exported, world):
    seen = world.laser_visible | world.sonar_visible
    assert exported["lines"] == _mm(world.segments[seen])


def test_export_aria_sensor_invisible_solids_are_forbidden_lines(exported, world):
    seen = world.laser_visible | world.sonar_visible
    forbidden = [tuple(int(v) for v in c[7:11]) for c in exported["cairns"]
                 if c[0] == "ForbiddenLine"]
    assert forbidden == _mm(world.segments[~seen])
    assert len(forbidden) > 0  # the IAS floor has table tops


def test_export_aria_header_describes_lines_and_world(exported):
    meta, lines = exported["meta"], np.array(exported["lines"])
    assert meta["NumLines"] == [str(len(lines))]
    assert meta["LineMinPos"] == [str(lines[:, [0, 2]].min()), str(lines[:, [1, 3]].min())]
    assert meta["LineMaxPos"] == [str(lines[:, [0, 2]].max()), str(lines[:, [1, 3]].max())]
    assert meta["MinPos"] == ["0", "0"] and meta["MaxPos"] == ["37200", "30000"]
    # no laser points, and no `NumPoints: 0`: ARIA's getArgUInt refuses a count of 0,
    # which makes AMRISim reject the whole map
    assert "NumPoints" not in meta and exported["points"] == []


def test_export_aria_robot_home_is_point_1_with_its_heading(exported):
    homes = [c for c in exported["cairns"] if c[0] in ("RobotHome", "Dock")]
    # AMRISim starts the robot at the first RobotHome (else the first Dock)
    assert homes[0][:4] == ["RobotHome", "21600", "9600", "180"]
    assert homes[0][4:7] == ["", "ICON", "Home"]


def test_export_aria_stations_are_goals_with_heading(exported):
    wp = parse_interpoints((MAP / "interpoints.txt").read_text())
    goals = {int(c[6]): c for c in exported["cairns"] if c[0] == "GoalWithHeading"}
    assert sorted(goals) == wp.stations
    for n in wp.stations:
        p = wp.points[n]
        x, y, th = (float(v) for v in goals[n][1:4])
        want = (np.degrees(p.final_angle) + 180) % 360 - 180
        assert (x, y) == (round(p.x * 1000), round(p.y * 1000))
        assert th == pytest.approx(want if want != -180 else 180)


def test_export_aria_of_a_map_with_errors_exits_1(tmp_path):
    d = tmp_path / "floor"
    shutil.copytree(MAP, d)
    (d / "Ias.wld").write_text("width 1000\nheight 1000\npush 0 0 0\n")
    r = runner.invoke(app, ["export", "aria", "--map", str(d), "--out", str(tmp_path / "x.map")])
    assert r.exit_code == 1
    assert "Ias.wld has 1 error" in r.output
    assert not (tmp_path / "x.map").exists()


def test_export_aria_into_a_missing_folder_exits_2(tmp_path):
    r = runner.invoke(app, ["export", "aria", "--out", str(tmp_path / "no" / "x.map")])
    assert r.exit_code == 2
    assert "no such folder" in r.output


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _amrisim() -> Path | None:
    """AMRISim as ``/work/shared/tools/build-amrisim.sh`` builds it, when it has been built."""
    import os

    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    binary = cache / "robias-amrisim" / "AMRISim" / "AMRISim"
    return binary if binary.is_file() and shutil.which("xvfb-run") else None


@pytest.mark.skipif(_amrisim() is None, reason="AMRISim is not built on this machine")
def test_amrisim_loads_the_exported_map_and_puts_the_robot_at_home(tmp_path):
    """The real reader: AMRISim (AriaCoda's ArMap) loads the file, with every line."""
    import os
    import signal
    import subprocess
    import time

    out = tmp_path / "ias.map"
    assert runner.invoke(app, ["export", "aria", "--out", str(out)]).exit_code == 0
    binary = _amrisim()
    log = tmp_path / "amrisim.log"
    with open(log, "w") as fh:
        proc = subprocess.Popen(
            ["xvfb-run", "-a", str(binary), "--no-gui", "--bind-to-address", "127.0.0.1",
             "--no-network-discovery", "--no-crash-restart", "-m", str(out),
             "-r", "peoplebot-sh:robias", "-p", str(free_port())],
            stdout=fh, stderr=subprocess.STDOUT, cwd=tmp_path, start_new_session=True,
            env=os.environ | {"AMRISIM": str(binary.parent)})
    want = "Starting robots at map's default starting place of: 21.600000, 9.600000, 180"
    try:
        deadline = time.monotonic() + 30
        while (want not in log.read_text(errors="replace") and proc.poll() is None
               and time.monotonic() < deadline):
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(20)
    text = log.read_text(errors="replace")
    assert want in text, text[-2000:]
    w = parse_world((MAP / "Ias.wld").read_text())
    seen = int((w.laser_visible | w.sonar_visible).sum())
    assert f"myNumLines: {seen}," in text
    assert "will be 37.200000 x 30.000000 meters in size" in text
