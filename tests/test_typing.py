"""The hand-written stubs match the compiled core, and the examples
type-check under mypy --strict."""

import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("mypy")
ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_stubtest_core():
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "dropsph._core", "--ignore-disjoint-bases"],
                       capture_output=True, text=True, cwd=ROOT / "tests")
    assert r.returncode == 0, r.stdout + r.stderr


def test_examples_pass_mypy_strict():
    examples = sorted(str(p) for p in (ROOT / "examples").glob("*.py"))
    r = subprocess.run([sys.executable, "-m", "mypy", "--strict", *examples], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
