"""The spread-factor notebook executes end to end at tiny resolution
(DROPSPH_NOTEBOOK_SMOKE=1), and is stored as generated, without outputs."""

import os
import subprocess
import sys

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NOTEBOOK = os.path.join(ROOT, "notebooks", "spread_factor_vs_weber.ipynb")


def test_notebook_is_stored_as_generated_without_outputs():
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_notebooks.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    nb = nbformat.read(NOTEBOOK, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None


def test_notebook_executes_at_tiny_resolution(monkeypatch, tmp_path):
    monkeypatch.setenv("DROPSPH_NOTEBOOK_SMOKE", "1")
    monkeypatch.setenv("RAYON_NUM_THREADS", os.environ.get("RAYON_NUM_THREADS", "1"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert "D/dx = 12" in text
    assert "runs: 3 ok, 0 failed" in text


REGIMES = os.path.join(ROOT, "notebooks", "impact_regimes.ipynb")


def test_regimes_notebook_executes_a_tiny_map(monkeypatch, tmp_path):
    """The impact-regimes notebook runs its smoke map (two We, 2D, D/dx 12)
    and loads the stored full map when it is there."""
    monkeypatch.setenv("DROPSPH_NOTEBOOK_SMOKE", "1")
    monkeypatch.setenv("DROPSPH_DOCS", os.path.join(ROOT, "docs"))
    monkeypatch.setenv("RAYON_NUM_THREADS", os.environ.get("RAYON_NUM_THREADS", "1"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(REGIMES, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert "D/dx = 12, cases: 2 ok, 0 failed" in text
    assert "full map: 48 cases from" in text
