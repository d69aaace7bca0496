"""Issue 6: the accuracy-vs-cost study runs at a tiny size and writes its
table and plot; errors fall with resolution where the scheme converges."""

import csv

import pytest

from dropsph import cli
from dropsph.bench import accuracy


def test_study_writes_table_and_plot(tmp_path):
    rc = cli.main(["bench", "accuracy", "--cases", "hydrostatic", "--configs", "riemann", "classic",
                   "--levels", "0", "--threads", "1", "--out", str(tmp_path)])
    assert rc == 0
    rows = list(csv.DictReader(open(tmp_path / "accuracy.csv")))
    assert [r["config"] for r in rows] == ["riemann", "classic"]
    for col in ("case", "config", "level", "particles", "error", "wall_s", "us_per_particle_step", "steps",
                "peak_rss_mb"):
        assert col in rows[0]
    assert all(float(r["error"]) < 0.05 and int(r["steps"]) > 0 and float(r["peak_rss_mb"]) > 0 for r in rows)
    assert (tmp_path / "pareto.png").stat().st_size > 1000
    assert "| config |" in (tmp_path / "accuracy.md").read_text()


@pytest.mark.xfail(strict=False, reason="known (docs/validation.md, open): the Riemann hydrostatic L2 error at t = 5 sqrt(H/g) "
                   "rises with resolution, 0.19%, 0.32%, 0.35% at H/10, H/15, H/20 (a pressure deficit growing with "
                   "the step count, also after a damped settling phase); classic WCSPH converges (1.2% -> 0.53%)")
def test_hydrostatic_error_falls_with_resolution():
    coarse = accuracy.run_one("hydrostatic", "riemann", 0, 1)
    fine = accuracy.run_one("hydrostatic", "riemann", 2, 1)
    assert not coarse["failed"] and not fine["failed"]
    assert fine["error"] < coarse["error"], (coarse["error"], fine["error"])
