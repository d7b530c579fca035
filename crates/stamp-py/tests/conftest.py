"""Shared fixtures: the repository's paths, the `stamp` command built by cargo, JSON helpers."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
FIXTURES = ROOT / "fixtures"
OFFICE1 = FIXTURES / "office1" / "problem.toml"
MINIMAL = FIXTURES / "tests" / "minimal.toml"
MOTIVATING = FIXTURES / "motivating" / "problem.toml"
PR2_URDF = FIXTURES / "pr2" / "pr2.urdf"
PR2_SRDF = FIXTURES / "pr2" / "pr2.srdf"

# The metrics that measure the machine rather than the run (as in the golden-file test).
MEASURED = ("time", "mem", "pct")


def without_measured(report):
    """A parsed `stamp solve --json` report (or its text) without the measured metrics."""
    if isinstance(report, str):
        report = json.loads(report)
    report = dict(report)
    report["metrics"] = {k: v for k, v in report["metrics"].items() if k not in MEASURED}
    return report


@pytest.fixture(scope="session")
def cli():
    """Runs the `stamp` command (STAMP_CLI, else the dev build cargo makes), returning
    (exit status, stdout, stderr)."""
    exe = os.environ.get("STAMP_CLI")
    if not exe:
        subprocess.run(["cargo", "build", "-p", "stamp", "--quiet"], cwd=ROOT, check=True)
        meta = subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--no-deps"],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        exe = Path(json.loads(meta.stdout)["target_directory"]) / "debug" / "stamp"

    def run(*args):
        out = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        return out.returncode, out.stdout, out.stderr

    return run
