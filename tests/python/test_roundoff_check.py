"""bench/roundoff_check.sh's statistics on synthetic runs (finished logs and metrics.csv written
here, so no run is started): each metric's means, standard deviations, the largest same-seed
difference and the difference of the means in standard errors, against Python's statistics module;
and one seed refused (no scatter from one packing)."""
import os
import statistics
import subprocess

SRC = os.environ.get("DIBBLE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(SRC, "bench", "roundoff_check.sh")

TORQUE = {"A": [61.5, 59.6, 73.4], "B": [64.8, 73.1, 63.2]}
BROKEN = {"A": [26000, 26500, 27200], "B": [26900, 26300, 27300]}


def write_run(out, v, seed, k):
    os.makedirs(os.path.join(out, f"{v}-{seed}"))
    with open(os.path.join(out, f"{v}-{seed}.log"), "w") as f:
        f.write(f"run finished at t = 1.9 s after 79167 steps ({100 + k} s wall, 600 steps/s)\n"
                f"kinetic energy: 0.001 J; coordination number: 4.37; bed top: 0.13 m\n"
                f"bonds: 99311 formed, 70000 intact, {BROKEN[v][k]} broken (1 in tension, 2 in shear)\n")
    with open(os.path.join(out, f"{v}-{seed}", "metrics.csv"), "w") as f:
        f.write("name,unit,value,doc\n")
        f.write(f"drive_torque_peak,N m,{TORQUE[v][k]},\"largest torque\"\n")
        f.write("exit_time,s,nan,\"never left\"\n")


def run(out, *seeds):
    return subprocess.run(["bash", SCRIPT, out, "/bin/true", "/bin/true", *seeds], capture_output=True, text=True)


def test_statistics_of_synthetic_runs(tmp_path):
    out = str(tmp_path / "rc")
    seeds = ["1", "2", "3"]
    for v in "AB":
        for k, s in enumerate(seeds):
            write_run(out, v, s, k)
    r = run(out, *seeds)
    assert r.returncode == 0, r.stderr
    rows = {line.split()[0]: line.split() for line in r.stdout.splitlines() if line.strip()}
    assert "exit_time" not in rows  # a metric that is nan in a run is left out
    for key, data in (("drive_torque_peak", TORQUE), ("bonds_broken", BROKEN)):
        a, b = data["A"], data["B"]
        sa, sb = statistics.stdev(a), statistics.stdev(b)
        z = (statistics.mean(b) - statistics.mean(a)) / ((sa ** 2 + sb ** 2) / 3) ** 0.5
        d = max(abs(y - x) for x, y in zip(a, b))
        got = [float(x) for x in rows[key][1:]]
        want = [statistics.mean(a), sa, statistics.mean(b), sb, d, d / sa, z]
        for g, w in zip(got, want):
            assert abs(g - w) <= 5e-3 * abs(w) + 0.006, (key, got, want)
    assert "A / B 1.000" in r.stdout  # the same wall times


def test_one_seed_is_refused(tmp_path):
    r = run(str(tmp_path / "rc"), "2021")
    assert r.returncode != 0
    assert "at least two seeds" in r.stderr
