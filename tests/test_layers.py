"""The layer contract of ``make lint`` (import-linter) holds, and it really fails on a
back-edge: a copy of the package where the core imports the simulator is refused."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).parent / "lint-imports"

pytestmark = pytest.mark.skipif(not LINT.exists(), reason="import-linter is not installed")


def lint(src: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(src))
    return subprocess.run([str(LINT), "--config", str(REPO / "pyproject.toml"), "--no-cache"],
                          capture_output=True, text=True, env=env, cwd=src, check=False)


def test_the_contracts_hold():
    r = lint(REPO / "src")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "BROKEN" not in r.stdout and r.stdout.count("KEPT") == 4


def test_torch_outside_training_breaks_the_contract(tmp_path):
    r = lint_with(tmp_path, "vision/learned.py", "import torch")
    assert r.returncode != 0
    assert "floorsight.vision is not allowed to import torch" in r.stdout, r.stdout


def lint_with(tmp_path: Path, module: str, line: str) -> subprocess.CompletedProcess:
    """Lint a copy of the package with ``line`` appended to ``module`` (a path in it)."""
    shutil.copytree(REPO / "src" / "floorsight", tmp_path / "floorsight",
                    ignore=shutil.ignore_patterns("__pycache__"))
    path = tmp_path / "floorsight" / module
    path.write_text(path.read_text() + f"\n{line}  # noqa\n")
    return lint(tmp_path)


def test_a_back_edge_breaks_the_contract(tmp_path):
    r = lint_with(tmp_path, "vision/blobs.py", "from floorsight.sim import world")
    assert r.returncode != 0
    assert "floorsight.vision is not allowed to import floorsight.sim" in r.stdout, r.stdout
