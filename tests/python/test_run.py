"""Runs from Python: whole or in pieces they are the CLI's run, bit for bit; progress callbacks stop
them; particle arrays are views; External bodies follow Python; checkpoints continue exactly."""
import numpy as np
import pytest

import dibble
from conftest import FILL, cli


def final_state(path):
    with dibble.Results(path) as r:
        f = r.frame(-1)
    order = np.argsort(f["id"])
    return f["time"], f["position"][order], f["velocity"][order]


def test_run_in_pieces_is_the_cli_run_bit_for_bit(fill_file, tmp_path):
    run = dibble.Run(dibble.Scenario(fill_file), out=tmp_path / "py")
    s = run.run(until=0.0071)
    assert not s["finished"] and abs(s["time"] - 0.0071) < run.dt
    s = run.run()
    assert s["finished"] and not s["interrupted"]
    rc, out = cli("run", fill_file, "--out", tmp_path / "cli", "--threads", "1")
    assert rc == 0, out
    t1, x1, v1 = final_state(tmp_path / "py" / "results.h5")
    t2, x2, v2 = final_state(tmp_path / "cli" / "results.h5")
    assert t1 == t2 and np.array_equal(x1, x2) and np.array_equal(v1, v2)
    # the same files beside it
    assert (tmp_path / "py" / "summary.txt").exists() and (tmp_path / "py" / "checkpoint.h5").exists()


def test_progress_callback_sees_the_run_and_can_stop_it(fill_file, tmp_path):
    seen = []

    def progress(p):
        seen.append((p["step"], p["time"]))
        return p["step"] < 200

    run = dibble.Run(dibble.Scenario(fill_file), out=tmp_path / "stop")
    s = run.run(progress=progress, every=50)
    assert [k for k, _ in seen] == [50, 100, 150, 200]
    assert s["finished"] and s["interrupted"] and abs(s["time"] - 200 * run.dt) < 1e-12
    assert "run INTERRUPTED" in s["summary"]
    with dibble.Results(run.results_path) as r:  # closed cleanly: readable, with the last frame
        assert abs(r.frame_times()[-1] - s["time"]) < 1e-12


def test_particle_arrays_are_views_into_the_solver(fill_file):
    run = dibble.Run(dibble.Scenario(fill_file))
    p = run.particles
    assert p["position"].shape == (600, 3) and p["radius"].shape == (600,)
    again = run.particles
    assert np.shares_memory(p["position"], again["position"]) and np.shares_memory(p["mass"], again["mass"])
    # mass = rho 4/3 pi r^3 (the soil's density from the library)
    assert np.allclose(p["mass"] / (4 / 3 * np.pi * p["radius"] ** 3), p["mass"][0] / (4 / 3 * np.pi * p["radius"][0] ** 3))
    # writing through the view reaches the solver: every particle thrown upwards at 1 m/s
    p["velocity"][:] = [0.0, 0.0, 1.0]
    run.run(until=10 * run.dt)
    v = run.particles["velocity"]
    assert np.all(v[:, 2] > 0.99)  # 10 steps of gravity take off 10 dt g, about 3e-4 m/s
    x0 = run.particles["position"][:, 2].copy()
    ids0 = run.particles["id"].copy()
    run.run(until=20 * run.dt)
    order = np.argsort(run.particles["id"])
    dz = run.particles["position"][order, 2] - x0[np.argsort(ids0)]
    assert np.all(dz > 0)


PLATE = """
[[bodies]]
name = "plate"
material = "steel"
motion = "{motion}"
{extra}
reference_point = [0.0, 0.0, 0.045]
[[meshes]]
body = "plate"
type = "plate"
size = [0.04, 0.04, 0.0]
edge = 0.005
translate = [0.0, 0.0, 0.045]
"""


def test_a_python_driven_body_is_a_body_in_constant_motion(tmp_path):
    """The plate comes down at 0.5 m/s into the falling bed: driven from Python every 20 steps it
    sees the forces a plate with motion = "constant" sees."""
    v = -0.5
    const = dibble.Scenario.from_text(FILL + PLATE.format(motion="constant", extra=f"velocity = [0.0, 0.0, {v}]"), "c.toml")
    ext = dibble.Scenario.from_text(FILL + PLATE.format(motion="external", extra=""), "e.toml")
    a, b = dibble.Run(const), dibble.Run(ext)
    assert b.body("plate")["external"] and not a.body("plate")["external"]
    with pytest.raises(ValueError, match="is not driven from outside"):
        a.set_body_state("plate", [0, 0, 0.045])
    fa, fb = [], []
    n = 0
    while a.time < 0.015:
        t = b.time
        b.set_body_state("plate", [0.0, 0.0, 0.045 + v * t], velocity=[0.0, 0.0, v])
        n += 20
        a.run(until=n * a.dt)
        b.run(until=n * b.dt)
        fa.append(a.body("plate")["force"][2])
        fb.append(b.body("plate")["force"][2])
        assert abs(a.body("plate")["position"][2] - b.body("plate")["position"][2]) < 1e-12
    fa, fb = np.array(fa), np.array(fb)
    assert np.max(np.abs(fa)) > 0.01  # it touched the soil
    assert np.allclose(fa, fb, rtol=1e-6, atol=1e-9 * np.max(np.abs(fa)))


def test_checkpoint_continues_the_run_exactly(fill_file, tmp_path):
    whole = dibble.Run(dibble.Scenario(fill_file), out=tmp_path / "whole")
    whole.run()
    first = dibble.Run(dibble.Scenario(fill_file), out=tmp_path / "first")
    first.run(until=0.01)
    ck = first.save_checkpoint(tmp_path / "mid.h5")
    first.finish()
    rest = dibble.Run(dibble.Scenario(fill_file), out=tmp_path / "rest", from_checkpoint=ck)
    assert abs(rest.time - 0.01) < rest.dt
    rest.run()
    t1, x1, v1 = final_state(tmp_path / "whole" / "results.h5")
    t2, x2, v2 = final_state(tmp_path / "rest" / "results.h5")
    assert t1 == t2 and np.array_equal(x1, x2) and np.array_equal(v1, v2)


def test_results_series_have_names_units_and_the_size_report(fill_file, tmp_path):
    run = dibble.Run(dibble.Scenario(fill_file), out=tmp_path / "r")
    run.run()
    with dibble.Results(run.results_path) as r:
        e = r.series("energy")
        assert e.columns[0] == "time" and e.units["time"] == "s"
        assert len(e) == 11 and np.all(np.diff(e["time"]) > 0)
        psd = r.series("psd_soil")
        assert np.isclose(psd["target_mass_fraction"].sum(), 1.0)
        assert psd["inserted_count"].sum() == 600
        # the inserted masses per class, recomputed from the first frame
        f = r.frame(0)
        m = 4 / 3 * np.pi * f["radius"] ** 3
        for k, d in enumerate([2e-3, 3e-3, 4e-3]):
            sel = np.isclose(2 * f["radius"], d)
            assert np.isclose(psd["inserted_mass_fraction"][k], m[sel].sum() / m.sum())
        assert "frames" not in r.series_names() and len(r) == 5
        with pytest.raises(KeyError, match="no series 'nope'"):
            r.series("nope")
        assert "py-fill" in r.scenario
