"""The 3D beta_max study script runs end to end at tiny size and
writes its figure and tables (the numbers in docs/validation.md come from a full run)."""

import csv
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_study_script_tiny(tmp_path):
    env = dict(os.environ, RAYON_NUM_THREADS=os.environ.get("RAYON_NUM_THREADS", "1"), MPLBACKEND="Agg")
    fig, table = tmp_path / "b.png", tmp_path / "t"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "impact_3d_study.py"), "--we", "483", "--resolution",
                        "6", "--resolution-2d", "8", "--t-end", "0.1", "--figure", str(fig), "--table", str(table)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.DictReader(open(f"{table}.csv")))
    assert [(row["dim"], row["we"]) for row in rows] == [("3", "483"), ("2", "483")]
    for row in rows:
        assert row["error"] == "" and float(row["beta_max"]) > 0
        assert abs(float(row["clanet"]) - 0.9 * 483**0.25) < 1e-5  # 6 significant digits in the CSV
    md = open(f"{table}.md").read()
    assert "| 3D | 483 |" in md and "| 2D | 483 |" in md
    # the plot can be redrawn from the tables alone
    fig.unlink()
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "impact_3d_study.py"), "--plot-only", "--figure",
                        str(fig), "--table", str(table)], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0 and fig.exists(), r.stdout + r.stderr
