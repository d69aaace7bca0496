"""Every Python snippet of docs/workflows.md runs as written (each
in a fresh interpreter, at the tiny sizes the page uses)."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "workflows.md"
BLOCKS = re.findall(r"```python\n(.*?)```", PAGE.read_text(), re.S)


def test_page_has_snippets_for_every_workflow():
    text = PAGE.read_text()
    for heading in ("Script", "Notebook", "Sweep", "ParaView", "Checkpoint"):
        assert re.search(rf"^## \d+\. {heading}", text, re.M), heading
    assert len(BLOCKS) >= 6


# the Dask snippet starts a LocalCluster (~10 s): the default suite already
# runs a sweep on one (test_sweep.py), so this copy runs with -m slow
CASES = [pytest.param(i, marks=pytest.mark.slow) if "LocalCluster" in b else i for i, b in enumerate(BLOCKS)]


@pytest.mark.parametrize("index", CASES)
def test_snippet_runs(index, tmp_path):
    code = BLOCKS[index]
    if "dask.distributed" in code:
        pytest.importorskip("dask.distributed")
    script = tmp_path / f"snippet_{index}.py"
    script.write_text(code)
    env = dict(os.environ, RAYON_NUM_THREADS=os.environ.get("RAYON_NUM_THREADS", "1"), MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, f"snippet {index}:\n{code}\n--- stdout\n{r.stdout}\n--- stderr\n{r.stderr}"
