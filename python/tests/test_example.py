"""examples/sim1.py runs and draws its figure."""

import os
import subprocess
import sys

import pytest

import fchps


def test_the_sim1_example_writes_its_figure(tmp_path):
    source = os.environ.get("FCHPS_SOURCE_DIR")
    if not source:
        pytest.skip("FCHPS_SOURCE_DIR is not set (run through ctest)")
    png = tmp_path / "sim1.png"
    p = subprocess.run([sys.executable, os.path.join(source, "examples", "sim1.py"), str(png)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000
    expected = fchps.run("sim1", set={"battery.cell.soc0": 0.6, "ekf.sample_time_s": 0.5}).figures["soc_final"]
    assert f"final SOC {expected:.6f}" in p.stdout
