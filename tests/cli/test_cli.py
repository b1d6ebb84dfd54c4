"""`python -m pipeline`: help, list, errors that name the problem."""

from __future__ import annotations

import subprocess
import sys

from tests.support import ROOT


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)


def test_cli_help_and_list():
    r = run_cli("--help")
    assert r.returncode == 0 and "build" in r.stdout and "clean" in r.stdout
    r = run_cli("list")
    assert r.returncode == 0, r.stderr
    assert "part1/euler_axis" in r.stdout


def test_cli_unknown_figure_lists_close_matches():
    r = run_cli("build", "part1/euler_axes", "-q", "ci")
    assert r.returncode == 2
    assert "unknown figure 'part1/euler_axes'" in r.stderr and "part1/euler_axis" in r.stderr


def test_cli_unknown_preset():
    r = run_cli("build", "part1/euler_axis", "-q", "ultra")
    assert r.returncode == 2 and "ultra" in r.stderr
