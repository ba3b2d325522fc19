"""The loop from Python: measurement files as data, and compare/history through the CLI's run pool."""
import os
import tomllib

import pytest

import dibble
from conftest import SOURCE, cli


def test_measurements_load_as_data_with_the_file_values():
    path = os.path.join(SOURCE, "examples", "measurements_seed.toml")
    ex = dibble.loop.load_measurements(path)
    raw = tomllib.load(open(path, "rb"))["experiments"]
    assert [e["name"] for e in ex] == [e["name"] for e in raw]
    for e, r in zip(ex, raw):
        assert [(s["channel"], s["value"], s["uncertainty"]) for s in e["scalars"]] == \
            [(s["channel"], s["value"], s["uncertainty"]) for s in r.get("scalars", [])]


def test_bad_measurement_file_names_file_and_line(tmp_path):
    bad = tmp_path / "m.toml"
    bad.write_text('[[experiments]]\nname = "a"\ntype = "repose"\nscenaro = "x"\n')
    with pytest.raises(dibble.ScenarioError) as e:
        dibble.loop.load_measurements(bad)
    assert e.value.line == 4 and "did you mean 'scenario'" in str(e.value)


def test_compare_from_python_is_the_cli_compare_and_shares_its_runs(tmp_path):
    """Twin data from the punch template (examples/custom_experiment), compared by the CLI and then
    from Python on the same folder: Python's compare runs nothing new and writes the same table."""
    kdir = os.path.join(SOURCE, "examples", "custom_experiment")
    data, out = tmp_path / "data.toml", tmp_path / "loop"
    rc, log = cli("synthesize", os.path.join(kdir, "template.toml"), "--model", os.path.join(kdir, "truth_cohesion.toml"),
                  "--write", data, "--out", tmp_path / "truth", "--jobs", "2")
    assert rc == 0, log
    rc, log = cli("compare", data, "--out", out, "--jobs", "2", "--ledger", tmp_path / "ledger")
    assert rc == 0, log
    cli_table = dibble.Table(out / "compare-baseline" / "compare.csv")
    os.rename(out / "compare-baseline" / "compare.csv", tmp_path / "cli_compare.csv")
    res = dibble.loop.compare(data, out=out, jobs=2, ledger=tmp_path / "ledger", name="again")
    assert res.status == 0, res.log
    campaigns = [l for l in res.log.splitlines() if l.startswith("campaign ")]
    assert campaigns and all(" 0 to run" in l for l in campaigns), res.log
    assert res["compare"].records == cli_table.records and len(cli_table) > 0
    h = dibble.loop.history(tmp_path / "ledger")
    assert h.status == 0 and "baseline" in h.log
