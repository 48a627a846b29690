"""``robias validate``, ``robias plan`` and ``robias map``: output, JSON, exit codes 0/1/2."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robias_console.cli import app

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "maps" / "ias"
runner = CliRunner()

BROKEN = """1 21600 9600 180 CORRIDOR 2400 HORIZONTAL
2 18700 6700 180 WALL 7700 SIDEWAYS
EDGE 1 99
FROB 3
"""


def run(*args: str):
    return runner.invoke(app, list(args))


@pytest.fixture
def broken(tmp_path: Path) -> Path:
    p = tmp_path / "broken.txt"
    p.write_text(BROKEN)
    return p


@pytest.fixture
def map_copy(tmp_path: Path) -> Path:
    d = tmp_path / "floor"
    shutil.copytree(MAP, d)
    return d


# ------------------------------------------------------------------ validate


def test_validate_ias_waypoints_reports_no_problem():
    r = run("validate", str(MAP / "interpoints.txt"))
    assert r.exit_code == 0
    assert r.stdout.strip().endswith("interpoints.txt: 0 errors, 0 warnings")


def test_validate_without_argument_checks_both_files_of_the_default_map():
    r = run("validate")
    assert r.exit_code == 0
    assert "Ias.wld: 0 errors, 0 warnings" in r.stdout
    assert "interpoints.txt: 0 errors, 0 warnings" in r.stdout


def test_validate_broken_file_prints_path_line_col_code_and_hint_and_exits_1(broken):
    r = run("validate", str(broken))
    assert r.exit_code == 1
    lines = r.stdout.splitlines()
    assert f"{broken}:2:28: error[E207]: expected HORIZONTAL or VERTICAL, got `SIDEWAYS`" in lines
    assert any(x.startswith(f"{broken}:3:8: error[E304]") for x in lines)
    assert any(x.startswith(f"{broken}:4:1: error[E201]") for x in lines)
    heads = [i for i, x in enumerate(lines) if x.startswith(str(broken) + ":")]
    for i in heads[:-1]:  # every diagnostic is followed by its hint line
        assert lines[i + 1].startswith("    hint: ")
    assert f"{broken}:1:1: warning[W310]: point 1 is on no edge" in lines
    assert lines[-1] == f"{broken}: 3 errors, 1 warning"


def test_validate_json_is_a_list_of_the_same_diagnostics(broken):
    r = run("validate", "--json", str(broken))
    assert r.exit_code == 1
    data = json.loads(r.stdout)
    assert [(d["line"], d["code"]) for d in data] == [(1, "W310"), (2, "E207"), (3, "E304"),
                                                      (4, "E201")]
    assert set(data[0]) >= {"path", "severity", "line", "col", "end_col", "code", "message",
                            "hint"}


def test_validate_json_of_a_clean_map_is_an_empty_list():
    r = run("validate", "--json")
    assert r.exit_code == 0 and json.loads(r.stdout) == []


def test_validate_missing_file_is_one_line_and_exit_2(tmp_path):
    r = run("validate", str(tmp_path / "nope.txt"))
    assert r.exit_code == 2
    want = f"robias: error: {tmp_path / 'nope.txt'}: no such file"
    assert r.stderr.strip().splitlines() == [want]


def test_validate_a_folder_is_unreadable_and_exit_2(tmp_path):
    r = run("validate", str(tmp_path))
    assert r.exit_code == 2 and "is a folder" in r.stderr


def test_validate_binary_garbage_gives_diagnostics_not_a_traceback(tmp_path):
    p = tmp_path / "garbage.txt"
    p.write_bytes(bytes(range(256)) * 8)
    r = run("validate", str(p))
    assert r.exit_code == 1
    assert r.exception is None or isinstance(r.exception, SystemExit)


def test_validate_uses_the_world_file_beside_the_waypoints(map_copy):
    ip = map_copy / "interpoints.txt"
    ip.write_text(ip.read_text().replace("35 9000 9600 0 CORRIDOR", "35 9000 9700 0 CORRIDOR"))
    r = run("validate", str(ip))
    assert r.exit_code == 1 and "error[E408]" in r.stdout


def test_validate_map_option_chooses_another_map_folder(map_copy):
    w = map_copy / "Ias.wld"
    w.write_text(w.read_text() + "\nfrobnicate 1 2\n")
    r = run("validate", "--map", str(map_copy))
    assert r.exit_code == 1 and "error[E101]" in r.stdout


def test_validate_a_world_file_checks_the_world_language(tmp_path):
    p = tmp_path / "x.wld"
    p.write_text("width 1000\nheight 1000\npop\n")
    r = run("validate", str(p))
    assert r.exit_code == 1 and f"{p}:3:1: error[E105]" in r.stdout


def test_validate_warnings_alone_exit_0(map_copy):
    ip = map_copy / "interpoints.txt"
    ip.write_text(ip.read_text().replace("EDGE 43 2 1.2", "EDGE 43 2 1.7"))
    r = run("validate", str(ip))
    assert r.exit_code == 0 and "warning[W308]" in r.stdout


# ------------------------------------------------------------------ plan


def test_plan_prints_sequence_lengths_and_doors():
    r = run("plan", "1", "9")
    assert r.exit_code == 0
    assert "1 32 33 34 42 41 40 46 9" in r.stdout
    assert "weighted length  21.02 m" in r.stdout
    assert "metric length    19.50 m" in r.stdout
    assert "34-42 at (12600, 8350) HORIZONTAL" in r.stdout


def test_plan_json():
    r = run("plan", "1", "9", "--json")
    d = json.loads(r.stdout)
    assert r.exit_code == 0 and d["points"] == [1, 32, 33, 34, 42, 41, 40, 46, 9]
    assert d["doors"][0]["edge"] == [34, 42]


def test_plan_to_an_unknown_station_is_a_clear_error():
    r = run("plan", "1", "99")
    assert r.exit_code == 1
    assert "target point 99 is not in the waypoint graph" in r.stderr
    assert "Traceback" not in r.output


def test_plan_to_an_unreachable_station_is_a_clear_error(map_copy):
    ip = map_copy / "interpoints.txt"
    ip.write_text(ip.read_text().replace("EDGE 45 3 1.2", ""))
    r = run("plan", "1", "3", "--map", str(map_copy))
    assert r.exit_code == 1 and "cannot be reached" in r.stderr


def test_plan_unknown_station_json_names_the_reason():
    r = run("plan", "1", "99", "--json")
    assert r.exit_code == 1 and json.loads(r.stdout)["reason"] == "unknown"


def test_plan_refuses_a_waypoint_file_with_errors(map_copy):
    ip = map_copy / "interpoints.txt"
    ip.write_text(ip.read_text() + "\nFROB\n")
    r = run("plan", "1", "9", "--map", str(map_copy))
    assert r.exit_code == 1 and "robias validate" in r.stderr


def test_plan_with_a_missing_map_is_exit_2(tmp_path):
    r = run("plan", "1", "9", "--map", str(tmp_path))
    assert r.exit_code == 2 and "no such file" in r.stderr


# ------------------------------------------------------------------ map


def test_map_has_the_requested_width_and_numbers_the_stations():
    r = run("map", "--width", "80")
    assert r.exit_code == 0
    art = r.stdout.splitlines()[:-1]
    assert max(len(x) for x in art) == 80
    text = "\n".join(art)
    for s in range(2, 11):
        assert str(s) in text
    assert "@" in text


def test_map_height_option_sets_the_rows():
    r = run("map", "--width", "60", "--height", "12")
    assert r.exit_code == 0 and len(r.stdout.splitlines()) == 12 + 1


def test_map_braille_uses_braille_characters():
    r = run("map", "--width", "60", "--braille")
    assert r.exit_code == 0
    assert any(0x2800 <= ord(c) <= 0x28FF for c in r.stdout)


def test_map_fits_the_terminal_by_default():
    r = CliRunner(env={"COLUMNS": "50", "LINES": "20"}).invoke(app, ["map"])
    lines = r.stdout.splitlines()
    assert r.exit_code == 0 and max(len(x) for x in lines[:-1]) <= 50 and len(lines) <= 20


# ------------------------------------------------------------------ as a program


def test_installed_command_runs_without_traceback(tmp_path):
    p = tmp_path / "broken.txt"
    p.write_text("EDGE\n\x00\xff 1 2\n")
    exe = Path(sys.executable).parent / "robias"
    r = subprocess.run([str(exe), "validate", str(p)], capture_output=True, text=True,
                       cwd=ROOT, timeout=60)
    assert r.returncode == 1 and "error[E203]" in r.stdout
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("command", [["validate"], ["plan", "1", "2"], ["map", "--width", "30"]])
def test_absurd_map_gives_messages_not_tracebacks(tmp_path, command):
    (tmp_path / "Ias.wld").write_text("width 1e300\nheight 5\n0 0 1e300 5\n")
    (tmp_path / "interpoints.txt").write_text("1 1 1\n2 1e299 2 0\nEDGE 1 2\n")
    r = run(*command, "--map", str(tmp_path))
    assert r.exception is None or isinstance(r.exception, SystemExit)
    assert r.exit_code in (0, 1)
