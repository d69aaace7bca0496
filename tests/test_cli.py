"""The main job (``python -m dropsph impact``) at a tiny resolution writes
every output file, the command-line structure dispatches, every option shows
its default, and errors are one line with status 2 before any run starts."""

import argparse
import csv
import json
import os
import subprocess
import sys
import time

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


def parsers(parser):
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from parsers(sub)


def test_every_option_has_help_showing_its_default():
    missing = []
    count = 0
    for p in parsers(cli.build_parser()):
        assert p.formatter_class is cli.HelpFormatter, p.prog
        fmt = p._get_formatter()
        for a in p._actions:
            if not a.option_strings or isinstance(a, (argparse._HelpAction, argparse._VersionAction)):
                continue
            count += 1
            text = fmt._get_help_string(a) if a.help else ""
            if a.default is not argparse.SUPPRESS and "default" not in text.lower():
                missing.append(f"{p.prog} {a.option_strings[-1]}: {text!r}")
    assert count > 30, count  # the walk reached the bench sub-commands
    assert not missing, "\n".join(missing)


@pytest.mark.parametrize("command", [["impact", "--we", "483", "--no-progress"], ["sweep", "--we", "483"]])
def test_unwritable_out_fails_at_once_with_one_line(command, tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")  # a folder under a file cannot be made, even as root
    t0 = time.perf_counter()
    rc = cli.main(command + ["--out", str(blocker / "out")])
    elapsed = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert rc == 2
    assert elapsed < 1.0, elapsed  # checked before any scene is built
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dropsph: error: --out"), err
    assert "Traceback" not in err


def test_debug_shows_the_error_itself(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    with pytest.raises(cli.CommandError):
        cli.main(["impact", "--out", str(blocker / "out"), "--debug"])
    with pytest.raises(cli.CommandError):
        cli.main(["--debug", "impact", "--out", str(blocker / "out")])


def test_bad_set_item_is_a_one_line_error(tmp_path, capsys):
    rc = cli.main(["impact", "--out", str(tmp_path), "--set", "no_equals_sign", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "OPTION=VALUE" in err, err


def test_error_exit_status_from_the_shell(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    r = subprocess.run([sys.executable, "-m", "dropsph", "sweep", "--out", str(blocker / "x")], capture_output=True,
                       text=True, env=dict(os.environ, RAYON_NUM_THREADS="1"))
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_usage_error_is_one_line(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["impact", "--resolution", "many"])
    err = capsys.readouterr().err
    assert e.value.code == 2
    assert len(err.strip().splitlines()) == 1 and "--resolution" in err, err
