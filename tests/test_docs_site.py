"""The documentation site (docs/conf.py: the Markdown pages, the notebooks
from their stored cells, the API reference from the docstrings) builds with
warnings as errors, so a broken link, figure or docstring fails here."""

import pathlib

import pytest

pytest.importorskip("sphinx")
pytest.importorskip("myst_nb")

ROOT = pathlib.Path(__file__).resolve().parents[1]


# the Sphinx extensions' own deprecation notices are Python warnings, not
# warnings of the build (those are what -W turns into a failure)
@pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::PendingDeprecationWarning")
def test_site_builds_without_warnings(tmp_path):
    from sphinx.cmd.build import build_main

    out, doctrees = tmp_path / "html", tmp_path / "doctrees"
    rc = build_main(["-W", "--keep-going", "-q", "-b", "html", "-d", str(doctrees), str(ROOT / "docs"), str(out)])
    assert rc == 0, "sphinx-build -W reported warnings (they are printed above)"
    for page in ("index", "api", "theory", "workflows", "notebooks/spread_factor_vs_weber"):
        assert (out / f"{page}.html").is_file(), page
    api = (out / "api.html").read_text()
    for name in ("dropsph.scenes.drop_impact", "dropsph.simulation.Simulation.run", "dropsph.sweep.sweep"):
        assert f'id="{name}"' in api, name
