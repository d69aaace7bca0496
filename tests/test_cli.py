"""The main job (``python -m dropsph impact``) at a tiny resolution writes
every output file, and the command-line structure dispatches."""

import csv
import json
import os
import subprocess
import sys

import pytest

from dropsph import cli, impact_report

FILES = ("spread_factor.png", "pressure_probes.png", "snapshots.png", "results.csv", "results.json")


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    out = tmp_path_factory.mktemp("impact")
    rc = cli.main(["impact", "--we", "483", "760", "--resolution", "12", "--t-end", "0.4", "--out", str(out),
                   "--no-progress"])
    return rc, out


def test_main_job_writes_every_file(job, capsys):
    rc, out = job
    assert rc == 0
    for name in FILES:
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    for name in FILES[:3]:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_results_json_summary(job):
    _, out = job
    doc = json.loads((out / "results.json").read_text())
    assert set(doc["cases"]) == {"483", "760"}
    for case in doc["cases"].values():
        for key in ("beta_max", "peak_pressure_pa", "run_time_s", "steps", "n_particles", "rioboo_deviation",
                    "beta_max_3d_correlations"):
            assert key in case, key
        assert set(case["peak_pressure_pa"]) == {"p1", "p2", "p3", "p1L"}
        assert set(case["beta_max_3d_correlations"]) == {"clanet", "laan", "pasandideh_fard"}
        assert case["steps"] > 0 and case["n_particles"] > 0 and case["beta_max"] > 0
        assert case["resolution"] == 12 and case["dim"] == 2
    assert doc["failures"] == {}


def test_results_csv_time_series(job):
    _, out = job
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert set(impact_report.CSV_COLUMNS) <= set(rows[0])
    wes = {r["we"] for r in rows}
    assert wes == {"483", "760"}
    t = [float(r["t_ms"]) for r in rows if r["we"] == "483"]
    assert t == sorted(t) and t[0] < 0 < t[-1]
    assert any(r["p2_pa"] for r in rows)  # P2 has values after contact


def test_parser_structure():
    assert "impact" in cli.COMMANDS
    assert cli.main([]) == 2  # no command: help and exit code 2
    with pytest.raises(SystemExit) as e:
        cli.main(["impact", "--help"])
    assert e.value.code == 0
    with pytest.raises(SystemExit):
        cli.main(["no-such-command"])


def test_module_entry_point():
    r = subprocess.run([sys.executable, "-m", "dropsph", "impact", "--help"], capture_output=True, text=True,
                       env=dict(os.environ, RAYON_NUM_THREADS="1"))
    assert r.returncode == 0 and "--resolution" in r.stdout and "--we" in r.stdout
