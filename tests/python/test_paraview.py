"""results.xdmf in ParaView (Debian's paraview + python3-paraview, pvbatch on an Xvfb the test starts): the
XDMF3 reader reads every frame with the particle arrays and the mesh pressure map, the particle
count of the last frame is the HDF5 file's, and examples/paraview/render.py renders a PNG."""
import json
import os
import select
import shutil
import subprocess

import numpy as np

import dibble
from conftest import FILL, SOURCE, cli
from test_run import PLATE


def start_xvfb():
    """A virtual X server of our own on a free display (-displayfd tells which). -noreset: without it
    Xvfb resets when its first client disconnects, and pvbatch's next connection then fails about
    every other time ("bad X server connection"; so does plain xvfb-run)."""
    r, w = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x1024x24", "-nolisten", "tcp", "-noreset"],
                              pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    os.close(w)
    number = b""
    while not number.endswith(b"\n"):
        ready, _, _ = select.select([r], [], [], 60)
        chunk = os.read(r, 16) if ready else b""
        if not chunk:
            server.kill()
            raise RuntimeError("Xvfb did not start: " + server.stderr.read().decode()[-2000:])
        number += chunk
    os.close(r)
    return server, ":" + number.decode().strip()


def test_paraview_reads_the_results_and_renders_them(tmp_path):
    for tool in ("pvbatch", "Xvfb"):
        assert shutil.which(tool), f"{tool} is missing: scripts/install-deps.sh installs paraview, python3-paraview and xvfb"
    scenario = tmp_path / "plate.toml"
    scenario.write_text(FILL.replace("end_time = 0.02", "end_time = 0.015").replace("frame_interval = 0.005", "frame_interval = 0.001")
                        + PLATE.format(motion="constant", extra="velocity = [0.0, 0.0, -1.5]"))
    rc, out = cli("run", scenario, "--out", tmp_path / "run")
    assert rc == 0, out
    png = tmp_path / "picture.png"
    server, display = start_xvfb()
    try:
        p = subprocess.run(["pvbatch", os.path.join(SOURCE, "examples", "paraview", "render.py"),
                            str(tmp_path / "run" / "results.xdmf"), str(png), "--summary"],
                           env=dict(os.environ, DISPLAY=display), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=600)
    finally:
        server.terminate()
        server.wait()
    assert p.returncode == 0, p.stdout[-3000:]
    line = [l for l in p.stdout.splitlines() if l.startswith("DIBBLE_SUMMARY ")]
    assert line, p.stdout[-3000:]
    seen = json.loads(line[0][len("DIBBLE_SUMMARY "):])
    with dibble.Results(tmp_path / "run" / "results.h5") as r:
        times = r.frame_times()
        last = r.frame(-1)
    assert len(seen["times"]) == len(times) == 16
    assert np.allclose(seen["times"], times, rtol=1e-5)
    particles = [b for b in seen["blocks"] if "radius" in b["point_arrays"]]
    meshes = [b for b in seen["blocks"] if "pressure" in b["cell_arrays"]]
    assert len(particles) == 1 and len(meshes) == 1
    assert set(particles[0]["point_arrays"]) >= {"velocity", "angular_velocity", "id", "material", "radius"}
    assert particles[0]["points"] == len(last["id"])
    assert meshes[0]["cells"] == 128 and "force" in meshes[0]["cell_arrays"]  # the 4 cm plate at 5 mm edges
    import matplotlib.image as mpimg
    img = mpimg.imread(png)
    assert img.shape[:2] == (900, 1200)
    assert img[..., :3].std() > 0.05  # not a blank picture
