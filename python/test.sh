#!/usr/bin/env bash
# The Python package's tests: a fresh venv, `pip install ./python` (maturin
# builds the module from this workspace), then `pytest python/tests` with the
# workspace's CLI to compare against. Run from anywhere; the second half of
# the README's test command.
#
# The module is built with Cargo's dev profile by default so that it reuses
# what `cargo test --workspace` compiled (the physics crates are optimised in
# that profile too); MATURIN_PEP517_ARGS="" builds the release wheel instead.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/python-venv
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet numpy pytest kubernetes-validate
export MATURIN_PEP517_ARGS="${MATURIN_PEP517_ARGS---profile dev}"
"$venv/bin/python" -m pip install --quiet ./python
# The CLI the tests compare with: the binary `cargo test --workspace` built
# (the same features; nothing to do right after it). `cargo build -p undersea`
# would resolve the features for that package alone and rebuild wgpu.
cargo test --workspace --locked --no-run --quiet
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
exec "$venv/bin/python" -m pytest -q python/tests
