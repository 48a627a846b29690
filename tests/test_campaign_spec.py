"""Campaign specs: the shipped ones parse; every bad spec is exit 2 naming file, key and
what was expected."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robias_console.campaign.spec import SpecError, load_spec, parse_seeds, parse_spec
from robias_console.cli import app
from robias_console.mapfiles import load_map
from robias_console.paths import default_map_dir

MAP = default_map_dir()
FILES = load_map(MAP)
NIGHTLY = MAP / "campaigns" / "nightly.toml"
runner = CliRunner()

GOOD = '''name = "small"
seeds = "3..5"
goto = 2
'''
FAMILY = '''
[[family]]
name = "n"
scenario = "nominal"
'''


def parse(text: str):
    return parse_spec(text, FILES, MAP, source="spec.toml")


def test_nightly_has_the_eight_families_of_at_least_50_seeds_touring_every_station():
    c = load_spec(NIGHTLY, FILES, MAP)
    assert [f.name for f in c.families] == ["nominal", "people", "people_rude", "obstacles",
                                            "chairs", "odometry", "start_offset", "doors"]
    assert all(len(f.seeds) >= 50 for f in c.families)
    assert all(f.tour and f.stations == tuple(range(2, 11)) for f in c.families)
    fam = {f.name: f for f in c.families}
    assert fam["people"].people.yields == 1.0 and fam["people_rude"].people.yields == 0.0
    assert fam["odometry"].odometry.values == (("scale_error", (-0.03, 0.03)),
                                               ("heading_drift_deg_per_m", (-1.5, 1.5)))
    assert fam["start_offset"].start_offset.theta == pytest.approx(
        (math.radians(-10), math.radians(10)))
    assert fam["doors"].accepts("ERROR", "door closed") and fam["doors"].accepts("OK", "reached")
    assert not fam["nominal"].accepts("ERROR", "door closed")


def test_family_settings_override_the_top_level_ones():
    c = parse(GOOD + FAMILY + '''tour = [3, 2]
on_error = "resume"
seeds = [9, 7]
''')
    f = c.families[0]
    assert (f.tour, f.stations, f.on_error, f.seeds) == (True, (3, 2), "resume", (9, 7))


def test_a_scenario_path_is_relative_to_the_spec_file(tmp_path):
    (tmp_path / "base.toml").write_text('name = "b"\nstart = 5\n')
    spec = tmp_path / "c.toml"
    spec.write_text(GOOD + '[[family]]\nname = "b"\nscenario = "base.toml"\n')
    assert load_spec(spec, FILES, MAP).families[0].scenario == tmp_path / "base.toml"


def test_seeds_override_replaces_every_familys_seeds():
    c = parse(GOOD + FAMILY).with_seeds(parse_seeds("10..11"))
    assert c.families[0].seeds == (10, 11) and c.runs == 2


def test_family_option_keeps_only_the_named_families_in_the_specs_order():
    c = load_spec(NIGHTLY, FILES, MAP).with_families(["doors", "nominal", "doors"])
    assert [f.name for f in c.families] == ["nominal", "doors"] and c.runs == 100


def test_an_unknown_family_is_exit_2_listing_the_specs_families(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["campaign", str(NIGHTLY), "--family", "nominal", "--family",
                                 "crowd", "--out", str(out)])
    assert result.exit_code == 2 and "Traceback" not in result.output
    names = ", ".join(f.name for f in load_spec(NIGHTLY, FILES, MAP).families)
    assert f"{NIGHTLY}: --family 'crowd' is not a family of the campaign (its families: " \
        f"{names})" in result.output
    assert not out.exists()  # nothing was planned or run


BAD = [
    ("unknown top key", GOOD + "colour = 1\n" + FAMILY, "`colour`", "expected one of"),
    ("no name", 'seeds = "1..2"\ngoto = 2\n' + FAMILY, "`name`", "campaign's name"),
    ("seeds backwards", GOOD.replace('"3..5"', '"5..3"') + FAMILY, "`seeds`", '"A..B"'),
    ("seeds repeated", GOOD.replace('"3..5"', "[1, 1]") + FAMILY, "`seeds`", "distinct"),
    ("no family", GOOD, "`family`", "[[family]]"),
    ("goto and tour", GOOD + "tour = [2]\n" + FAMILY, "`goto`", "not both"),
    ("unknown station", GOOD.replace("goto = 2", "goto = 40") + FAMILY, "`goto`",
     "a station of the waypoints"),
    ("tour station", GOOD.replace("goto = 2", "tour = [2, 1]") + FAMILY, "`tour[1]`",
     "a station"),
    ("on_error", GOOD + 'on_error = "retry"\n' + FAMILY, "`on_error`", '"stop"'),
    ("family unknown key", GOOD + FAMILY + "colour = 2\n", "`family[0].colour`",
     "expected one of"),
    ("family name", GOOD + FAMILY.replace('"n"', '"a b"'), "`family[0].name`", "letters"),
    ("duplicate family", GOOD + FAMILY + FAMILY, "`family[1].name`", "no other family"),
    ("unknown scenario", GOOD + FAMILY.replace('"nominal"', '"nowhere"'),
     "`family[0].scenario`", "a scenario of the map"),
    ("expect reason", GOOD + FAMILY + 'expect = {outcome = "ERROR", reason = "tired"}\n',
     "`family[0].expect.reason`", '"door closed"'),
    ("expect word", GOOD + FAMILY + 'expect = "fine"\n', "`family[0].expect`", '"ok"'),
    ("range backwards", GOOD + FAMILY + "[family.odometry]\nscale_error = [0.03, -0.03]\n",
     "`family[0].odometry.scale_error`", "lo <= hi"),
    ("range bounds", GOOD + FAMILY + "[family.odometry]\nnoise = 0.9\n",
     "`family[0].odometry.noise`", "a fraction in 0..0.5"),
    ("door centre", GOOD + FAMILY + "[family.doors]\nat = [[100, 100]]\n",
     "`family[0].doors.at[0]`", "the centre of a DOOR edge"),
    ("too many doors", GOOD + FAMILY + "[family.doors]\ncount = 9\n",
     "`family[0].doors.count`", "at most 3"),
    ("count type", GOOD + FAMILY + '[family.boxes]\ncount = "two"\n',
     "`family[0].boxes.count`", "a count 0..20"),
    ("where point", GOOD + FAMILY + "[family.people]\nwhere = [1, 99]\n",
     "`family[0].people.where[1]`", "a point number"),
    ("path kind", GOOD + FAMILY + '[family.people]\npaths = ["around"]\n',
     "`family[0].people.paths`", '"across", "along"'),
    ("chair table", GOOD + FAMILY + "[family.chairs]\nsize = 3\n", "`family[0].chairs.size`",
     "expected one of"),
    ("not toml", "name = \n", "spec.toml", "not valid TOML"),
]


@pytest.mark.parametrize(("text", "key", "expected"), [b[1:] for b in BAD],
                         ids=[b[0] for b in BAD])
def test_a_bad_spec_names_file_key_and_what_was_expected(text, key, expected):
    with pytest.raises(SpecError) as err:
        parse(text)
    msg = str(err.value)
    assert msg.startswith("spec.toml: ") and key in msg and expected in msg, msg


def test_a_bad_spec_is_exit_2_with_the_message_and_no_traceback(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text(GOOD + FAMILY + "[family.people]\nspeed = [0.5, 9]\n")
    result = runner.invoke(app, ["campaign", str(spec), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert f"{spec}: `family[0].people.speed[1]`: expected a speed in m/s" in result.output
    assert "Traceback" not in result.output


def test_a_missing_spec_file_is_exit_2(tmp_path):
    result = runner.invoke(app, ["campaign", str(tmp_path / "none.toml")])
    assert result.exit_code == 2 and "cannot read the campaign spec" in result.output


def test_bad_seeds_option_is_exit_2():
    result = runner.invoke(app, ["campaign", str(NIGHTLY), "--seeds", "7..x"])
    assert result.exit_code == 2 and "`--seeds`" in result.output


def test_every_shipped_campaign_parses():
    specs = sorted(Path(MAP / "campaigns").glob("*.toml"))
    assert specs
    for s in specs:
        assert load_spec(s, FILES, MAP).runs > 0
