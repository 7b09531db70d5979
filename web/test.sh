#!/usr/bin/env bash
# The web page's tests (README's test command runs this after the Rust and Python
# tests): build the page (web/build.sh) and the native CLI, then web/test.py opens the
# page in headless Chromium (chromium + chromium-driver) on SwiftShader's WebGPU and
# compares it with the native renderer. Under CI every tool is required; elsewhere a
# missing browser or wasm toolchain skips with what to install.
set -euo pipefail
cd "$(dirname "$0")/.."
missing=()
command -v chromium >/dev/null 2>&1 || missing+=("chromium")
command -v chromedriver >/dev/null 2>&1 || missing+=("chromium-driver")
if [ ${#missing[@]} -gt 0 ]; then
  msg="web/test.sh: needs ${missing[*]} (Debian: apt-get install chromium chromium-driver)"
  if [ "${CI:-}" = "true" ]; then echo "$msg" >&2; exit 1; fi
  echo "$msg: skipped" >&2
  exit 0
fi
set +e
bash web/build.sh
rc=$?
set -e
if [ $rc -eq 2 ] && [ "${CI:-}" != "true" ]; then echo "web/test.sh: no web toolchain (above): skipped" >&2; exit 0; fi
[ $rc -eq 0 ] || exit $rc
cargo build --workspace --locked --bins --quiet
export UNDERSEA_BIN="${CARGO_TARGET_DIR:-$PWD/target}/debug/undersea"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
python3 web/test.py
