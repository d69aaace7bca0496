"""``python -m dropsph bench all --quick``: every figure of the performance
page at a tiny size, written with the date, command, core count and load.
No number is asserted (speed is shown by benchmarks, never by tests)."""

from __future__ import annotations

import os

from dropsph import cli


def test_quick_bench_all_writes_every_figure(tmp_path, capsys):
    out = tmp_path / "benchmarks.md"
    assert cli.main(["bench", "all", "--quick", "--output", str(out)]) == 0
    text = out.read_text()
    for needle in ("peer dam break", 'integrator="pec"', "2D paper case", "3D impact",
                   "relaxed drop from the cache", "small scene", "peak memory", "PySPH not run (--quick)",
                   f"{os.cpu_count()} cores", "command: `python -m dropsph bench all --quick`", "UTC"):
        assert needle in text, needle
    # every table row has its load column filled
    rows = [ln for ln in text.splitlines() if ln.startswith("| ") and "---" not in ln][1:]
    assert len(rows) == 8
    assert all(ln.count("|") >= 6 for ln in rows)
    assert "wrote" in capsys.readouterr().out
