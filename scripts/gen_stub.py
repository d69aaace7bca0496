"""Write the parts of _core.pyi and README.md generated from the physics options.

The table of physics options lives in src/options.rs; the built core exposes
it as ``dropsph._core.physics_options()``. This script rewrites the marked
blocks (the ``_PhysicsDict`` TypedDict of the stub, the README's option
table) from it, so run it after changing an option and rebuilding:

    python scripts/gen_stub.py          # rewrite the blocks
    python scripts/gen_stub.py --check  # exit 1 if a block is stale

tests/test_options_schema.py makes the same check.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

from dropsph import _options

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="report stale blocks instead of rewriting them")
    args = parser.parse_args()
    stale = []
    for rel, begin, end, block in _options.generated_parts():
        path = ROOT / rel
        new, changed = _options.replace_block(path.read_text(), begin, end, block)
        if changed:
            stale.append(rel)
            if not args.check:
                path.write_text(new)
    verb = "stale" if args.check else "rewritten"
    print(f"{verb}: {', '.join(stale)}" if stale else "up to date")
    return 1 if (stale and args.check) else 0


if __name__ == "__main__":
    sys.exit(main())
