"""The PySPH peer script ships with the package, so ``bench peers`` runs
from an installed dropsph, not only from a source checkout."""

import ast

from dropsph.bench import peers


def test_peer_script_is_found_inside_the_package():
    script = peers._peer_script()
    assert script.is_file()
    assert "dropsph" in script.parts and "peer_scripts" in script.parts
    # a PySPH application printing the BENCH line that bench peers parses
    source = script.read_text()
    ast.parse(source)
    assert "from pysph" in source and "BENCH" in source
