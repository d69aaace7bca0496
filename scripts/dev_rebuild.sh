#!/usr/bin/env bash
# Developer helper: rebuild the Rust extension in place for an editable
# install, swapping the .so atomically (rename) so running Python processes
# keep their mapped copy. Users never need this: `pip install .` builds it.
set -euo pipefail
cd "$(dirname "$0")/.."
PYO3_BUILD_EXTENSION_MODULE=1 cargo build --release --features python --lib --quiet
cp target/release/libdropsph.so python/dropsph/_core.abi3.so.new
mv -f python/dropsph/_core.abi3.so.new python/dropsph/_core.abi3.so
