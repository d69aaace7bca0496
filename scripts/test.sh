#!/usr/bin/env bash
# The whole test suite on a fresh machine: install the package with its test
# extras (builds the Rust core through maturin), then the Rust unit tests and
# the pytest suite. `.ci/run` calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check ".[test]"
cargo test --quiet
python3 -m pytest -q tests "$@"
