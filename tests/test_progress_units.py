"""The progress bar of ``Simulation.run`` shows the simulated time in units
that read at the scale of the run: t* for scenes with a time scale, ms for
short runs (seconds with tqdm's format read 0.00/0.00 for a whole run)."""

import re

import dropsph
from dropsph import scenes


def bar_text(capsys):
    return capsys.readouterr().err.replace("\r", "\n")


def test_short_run_in_ms(capsys):
    sim = dropsph.Simulation(scenes.hydrostatic_tank(width=0.05, depth=0.05, dx=0.005))
    sim.run(0.002, progress=True)
    text = bar_text(capsys)
    assert "t [ms] = 2 / 2" in text, text
    assert "0.00/0.00" not in text


def test_scene_with_time_scale_in_t_star(capsys):
    sim = dropsph.Simulation(scenes.drop_impact(resolution=8, relax=False))
    m = sim.scene.meta
    sim.run(m["impact_time"] + 0.05 * m["time_scale"], progress=True)
    text = bar_text(capsys)
    # t* counts from contact, so the run starts before 0
    assert re.search(r"t\* = -0\.\d+ / 0\.05", text), text
    assert "t* = 0.05 / 0.05" in text, text
