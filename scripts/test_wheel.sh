#!/usr/bin/env bash
# Build the abi3 wheel, install it into a fresh virtual environment without a
# Rust toolchain on PATH, and run a representative subset of the test suite
# from outside the source tree, so the installed wheel (not python/) is what
# the tests import.
#
#   bash scripts/test_wheel.sh [WORKDIR]     (default: a new temporary folder)
#
# Steps and checks:
#   1. pip wheel . -w WORKDIR/dist --no-deps   (maturin builds the Rust core)
#   2. the wheel's tag is cp3X-abi3-<platform>: one wheel for every CPython >= 3.9
#   3. python -m venv WORKDIR/venv; pip install the wheel with its [test] extras,
#      binary packages only (--only-binary :all:), with cargo/rustc removed from
#      PATH: nothing may need a Rust toolchain (or any compiler) at install time
#   4. dropsph imports from the venv's site-packages, _core.pyi, py.typed and
#      the PySPH peer script ship
#   5. pytest on a copy of tests/ and examples/ in WORKDIR/run (no PYTHONPATH)
set -euo pipefail
SRC="$(cd "$(dirname "$0")/.." && pwd)"
WORK="${1:-$(mktemp -d -t dropsph-wheel-XXXXXX)}"
mkdir -p "$WORK"
WORK="$(cd "$WORK" && pwd)"
PY="${PYTHON:-python3}"
unset PYTHONPATH
echo "== work folder: $WORK"

echo "== 1. building the wheel"
rm -rf "$WORK/dist"
"$PY" -m pip wheel "$SRC" -w "$WORK/dist" --no-deps --quiet --disable-pip-version-check
WHEEL="$(ls "$WORK"/dist/dropsph-*.whl)"
echo "   $(basename "$WHEEL") ($(du -h "$WHEEL" | cut -f1))"

echo "== 2. wheel tag"
case "$(basename "$WHEEL")" in
    *-abi3-*) echo "   abi3: ok" ;;
    *) echo "   FAIL: not an abi3 wheel: $(basename "$WHEEL")" >&2; exit 1 ;;
esac

echo "== 3. fresh venv, install without a Rust toolchain"
rm -rf "$WORK/venv"
"$PY" -m venv "$WORK/venv"
VPY="$WORK/venv/bin/python"
# PATH without cargo/rustc (~/.cargo/bin) and without the pyenv shims
CLEAN_PATH="$WORK/venv/bin:/usr/local/bin:/usr/bin:/bin"
if PATH="$CLEAN_PATH" command -v cargo >/dev/null 2>&1 || PATH="$CLEAN_PATH" command -v rustc >/dev/null 2>&1; then
    echo "   note: a system-wide cargo/rustc is on the clean PATH; --only-binary still forbids source builds"
fi
env -u CARGO_HOME -u RUSTUP_HOME PATH="$CLEAN_PATH" "$VPY" -m pip install --quiet --disable-pip-version-check \
    --only-binary :all: "${WHEEL}[test]"
echo "   installed: $("$VPY" -m pip list --format=freeze 2>/dev/null | grep -ci '') packages"

echo "== 4. the installed package is the one imported"
mkdir -p "$WORK/run"
(cd "$WORK/run" && env PATH="$CLEAN_PATH" "$VPY" - <<'EOF'
import os, sys, dropsph, dropsph._core as core
here = os.path.dirname(dropsph.__file__)
assert here.startswith(sys.prefix), f"dropsph imported from {here}, not the venv {sys.prefix}"
for f in ("_core.pyi", "py.typed", "bench/peer_scripts/pysph_dam_break.py"):
    assert os.path.exists(os.path.join(here, f)), f"{f} missing from the wheel"
print(f"   dropsph {dropsph.__version__} from {here}; core {os.path.basename(core.__file__)}")
EOF
)

echo "== 5. tests from outside the source tree"
rm -rf "$WORK/run/tests" "$WORK/run/examples"
cp -r "$SRC/tests" "$SRC/examples" "$WORK/run/"
find "$WORK/run" -name __pycache__ -prune -exec rm -rf {} +
SUBSET=(
    tests/test_api_views.py
    tests/test_api_errors.py
    tests/test_determinism_threads.py
    tests/test_checkpoint.py
    tests/test_io_vtk.py
    tests/test_impact_3d.py
    tests/test_sweep.py
    tests/test_typing.py
    tests/test_api_docs.py
)
cd "$WORK/run"
env PATH="$CLEAN_PATH" RAYON_NUM_THREADS="${RAYON_NUM_THREADS:-1}" "$VPY" -m pytest -q -p no:cacheprovider \
    -o markers="slow: long runs" -m "not slow" "${SUBSET[@]}"
echo "== wheel test passed: $(basename "$WHEEL")"
