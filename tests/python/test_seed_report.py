# examples/seed/report.py reads the loop's folders (the run pool, the beds). The pool keeps an
# earlier dibble's runs under their old ids when a type's results version is raised (docs/loop.md),
# so the report must tell them apart from this dibble's: a pool run's notes.txt holds its results
# version, the bed's record the current one. On synthetic folders (no run is made).
import importlib.util
import os

from conftest import SOURCE

spec = importlib.util.spec_from_file_location("seed_report", os.path.join(SOURCE, "examples", "seed", "report.py"))
report = importlib.util.module_from_spec(spec)
spec.loader.exec_module(report)

SETS = ["pairs.soil-soil.friction=0.13"]


def make_run(folder, name, extra="", notes=None, need="metrics.csv"):
    d = os.path.join(folder, name)
    os.makedirs(d)
    with open(os.path.join(d, "command.txt"), "w") as f:
        f.write(f"dibble run examples/planting_seed.toml --out {d} --threads 2 --set {SETS[0]}{extra} \n")
    if notes is not None:
        with open(os.path.join(d, "notes.txt"), "w") as f:
            f.write(notes)
    open(os.path.join(d, need), "w").close()
    return d


def test_only_the_current_results_versions_runs_are_found(tmp_path):
    work = str(tmp_path / "loop")
    pool = os.path.join(work, "runs", "cases")
    beds = os.path.join(work, "beds")
    os.makedirs(os.path.join(beds, "models"))
    with open(os.path.join(beds, "models", "planting-seed.txt"), "w") as f:
        f.write(SETS[0] + "\nresults-version=3\n")
    bed = make_run(os.path.join(beds, "cases"), "planting-seed")  # a bed: current by its record
    seed = " --set factories.soil.seed=4021"
    old = make_run(pool, "planting-seed.rep1-aaaaaaaa", seed)  # made before notes: version 1 or 2
    older = make_run(pool, "planting-seed.rep1-bbbbbbbb", seed, notes="results-version=2\n")
    new = make_run(pool, "planting-seed.rep1-cccccccc", seed, notes="results-version=3\n")
    lab = make_run(pool, "repose-seed.base-dddddddd")  # a type without a bed: version 1, no notes
    assert report.find_runs(work, "planting_seed.toml", SETS, set(), need="metrics.csv", packings=True) == [new]
    own = report.find_runs(work, "planting_seed.toml", SETS, set(), need="metrics.csv")
    assert bed in own and lab in own and old not in own and older not in own
    # Without a bed record (a version-1 type) the runs without notes are the current ones.
    os.remove(os.path.join(beds, "models", "planting-seed.txt"))
    assert report.find_runs(work, "planting_seed.toml", SETS, set(), need="metrics.csv", packings=True) == [old]
