"""Shared helpers of the Python API's tests (run by ctest with PYTHONPATH=<build>/python)."""

import json
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    """The command-line program of the same build (ctest sets FCHPS_CLI)."""
    path = os.environ.get("FCHPS_CLI")
    if not path:
        pytest.skip("FCHPS_CLI is not set (run through ctest)")
    return path


def run_cli(cli, *args, cwd=None):
    """Runs the program; returns (exit status, stdout, stderr)."""
    p = subprocess.run([cli, *args], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def read_summary(folder):
    with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
        return json.load(f)
