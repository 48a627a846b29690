"""``robias goto`` and ``robias tour``: outputs and exit codes (0 OK, 1 ERROR, 2 bad usage)."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from robias_console.cli import app

runner = CliRunner()
FIELDS = {"outcome", "reason", "station", "sim_time_s", "wall_time_s", "final_error_m",
          "final_heading_error_deg", "bumper_contacts", "path_length_m", "planned_length_m",
          "localizations", "events"}


def test_goto_json_is_one_object_with_the_figures_and_exit_0():
    result = runner.invoke(app, ["goto", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert FIELDS <= set(data)
    assert data["outcome"] == "OK" and data["reason"] == "reached" and data["station"] == 2
    assert {"count", "mean_correction_m"} <= set(data["localizations"])


def test_goto_summary_names_the_outcome():
    result = runner.invoke(app, ["goto", "2"])
    assert result.exit_code == 0
    assert "GoTo(2): OK (reached)" in result.stdout


def test_goto_to_an_unknown_station_is_an_error_exit_1():
    result = runner.invoke(app, ["goto", "99", "--json"])
    assert result.exit_code == 1
    assert json.loads(result.stdout)["reason"] == "invalid target"


def test_goto_door_closed_exits_1_with_the_visitor_message():
    result = runner.invoke(app, ["goto", "2", "--scenario", "pclabor_door_closed"])
    assert result.exit_code == 1
    assert "Door closed, please open it" in result.stdout


def test_goto_with_a_missing_scenario_is_bad_usage_exit_2(tmp_path):
    result = runner.invoke(app, ["goto", "2", "--scenario", str(tmp_path / "nope.toml")])
    assert result.exit_code == 2
    assert "nope.toml" in result.output and "Traceback" not in result.output


def test_goto_with_an_unknown_scenario_name_lists_the_known_ones():
    result = runner.invoke(app, ["goto", "2", "--scenario", "nosuch"])
    assert result.exit_code == 2
    assert "nominal" in result.output


def test_goto_with_a_broken_scenario_names_file_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nseed = "seven"\n')
    result = runner.invoke(app, ["goto", "2", "--scenario", str(bad)])
    assert result.exit_code == 2
    assert "bad.toml" in result.output and "seed" in result.output


def test_tour_json_gives_one_object_per_leg():
    result = runner.invoke(app, ["tour", "2", "3", "--json"])
    assert result.exit_code == 0, result.output
    legs = json.loads(result.stdout)
    assert [leg["station"] for leg in legs] == [2, 3]
    assert all(FIELDS <= set(leg) for leg in legs)


def test_tour_prints_a_table_of_the_legs():
    result = runner.invoke(app, ["tour", "2", "3"])
    assert result.exit_code == 0
    assert "Tour" in result.stdout and "reached" in result.stdout


def test_tour_skip_goes_on_after_an_error_and_exits_1():
    result = runner.invoke(app, ["tour", "2", "3", "--scenario", "pclabor_door_closed",
                                 "--on-error", "skip", "--json"])
    assert result.exit_code == 1
    legs = json.loads(result.stdout)
    assert [leg["reason"] for leg in legs] == ["door closed", "door closed"]


def test_tour_resume_asks_resume_at_most_max_resumes_times():
    result = runner.invoke(app, ["tour", "2", "--scenario", "pclabor_door_closed",
                                 "--on-error", "resume", "--resume-after", "5",
                                 "--max-resumes", "2", "--json"])
    assert result.exit_code == 1
    (leg,) = json.loads(result.stdout)
    assert leg["resumes"] == 2 and leg["reason"] == "door closed"


def test_tour_rejects_an_unknown_on_error_policy():
    result = runner.invoke(app, ["tour", "2", "--on-error", "retry"])
    assert result.exit_code == 2
    assert "stop, resume, skip" in result.output
