"""Scenarios from Python: the CLI's validation and messages, keys read and set, TOML written back."""
import tomllib

import pytest

import dibble
from conftest import cli


def test_builtins_load_and_keys_read_with_defaults():
    assert "planting" in dibble.builtin_scenarios()
    sc = dibble.Scenario.builtin("settle")
    text = tomllib.loads(sc.to_toml())
    assert sc["run.end_time"] == text["run"]["end_time"]
    assert sc["factories.0.type"] == text["factories"][0]["type"]
    assert sc["factories"][0]["name"] == sc["factories.0.name"]
    # a key the file leaves at its default: the schema's default
    assert sc["factories.0.psd"] == "none"
    with pytest.raises(KeyError):
        sc["run.no_such_key"]


def test_set_validates_like_the_cli_and_keeps_the_scenario(fill_file):
    sc = dibble.Scenario(fill_file)
    sc["factories.soil.count"] = 300
    assert sc["factories.soil.count"] == 300
    with pytest.raises(dibble.ScenarioError) as e:
        sc["run.end_time"] = -1.0
    assert e.value.key == "run.end_time"
    assert "outside the allowed range [0, 1e+06] s" in str(e.value)
    assert sc["run.end_time"] == 0.02 and sc.overrides == ["factories.soil.count=300"]
    # The CLI says the same of the same --set.
    rc, out = cli("check", fill_file, "--set", "run.end_time=-1.0")
    assert rc == 2 and e.value.problems[0] in out


def test_file_errors_carry_file_line_column_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[run]\nend_tme = 1.0\n")
    with pytest.raises(dibble.ScenarioError) as e:
        dibble.Scenario(bad)
    assert e.value.file == str(bad) and e.value.line == 2 and e.value.column == 1
    assert "did you mean 'end_time'" in e.value.problems[0]
    with pytest.raises(dibble.ScenarioError) as e:
        dibble.Scenario.from_text("[[factories]]\nname = \"f\"\ntype = \"fill\"\npsd = \"sieve\"\n", "mine.toml")
    assert any("mine.toml:" in p for p in e.value.problems)


def test_written_toml_loads_back_to_the_same_scenario(fill_file, tmp_path):
    sc = dibble.Scenario(fill_file).set("factories.soil.seed", 9).set("run.name", "renamed")
    out = sc.write(tmp_path / "again.toml")
    again = dibble.Scenario(out)
    assert again["factories.soil.seed"] == 9 and again.name == "renamed"
    assert tomllib.loads(again.to_toml()) == tomllib.loads(sc.to_toml())
    copy = sc.copy()
    copy["factories.soil.seed"] = 10
    assert sc["factories.soil.seed"] == 9


def test_check_reports_the_cli_time_step(fill_file):
    info = dibble.Scenario(fill_file).check()
    rc, out = cli("check", fill_file)
    assert rc == 0 and info["time_step_message"] in out
    assert info["factories"] == 1 and info["walls"] == 1 and info["time_step"] > 0
