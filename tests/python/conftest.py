# pytest for `import dibble` (python/): run by ctest (tests/CMakeLists.txt) with Debian's
# /usr/bin/python3, PYTHONPATH=<build>/python and DIBBLE_CLI=<build>/app/dibble.
import os
import subprocess

import pytest

CLI = os.environ.get("DIBBLE_CLI", "")
SOURCE = os.environ.get("DIBBLE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

# A small bed: 600 spheres of three sizes (by mass) filled into a box on a floor, falling for 20 ms.
FILL = """[run]
name = "py-fill"
end_time = 0.02
frame_interval = 0.005
progress_interval = 0
[library]
materials = "builtin:seed"
[domain]
min = [-0.03, -0.03, -0.01]
max = [0.03, 0.03, 0.08]
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[factories]]
name = "soil"
type = "fill"
material = "soil"
region_min = [-0.025, -0.025, 0.002]
region_max = [0.025, 0.025, 0.06]
count = 600
seed = 5
psd = "discrete"
psd_sizes = [[2e-3, 0.3], [3e-3, 0.4], [4e-3, 0.3]]
[[sensors]]
name = "energy"
type = "kinetic_energy"
interval = 0.002
"""


def cli(*args, cwd=None):
    """Runs the dibble CLI; returns (exit code, output)."""
    p = subprocess.run([CLI, *map(str, args)], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


@pytest.fixture
def fill_file(tmp_path):
    path = tmp_path / "fill.toml"
    path.write_text(FILL)
    return path
