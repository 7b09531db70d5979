#!/usr/bin/env bash
# Builds the web page into web/dist/ (index.html at its root; host it with any
# static file server). Needs a wasm32 Rust toolchain and wasm-bindgen-cli at
# the wasm-bindgen version of Cargo.lock; says which is missing otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
# Where `cargo install` puts wasm-bindgen (not on PATH with Debian's own cargo).
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3; exit }' Cargo.lock)
if [ "${1:-}" = "--wasm-bindgen-version" ]; then
  echo "$want"
  exit 0
fi
# Its own target folder (std is built from source for wasm32); UNDERSEA_WEB_TARGET_DIR moves it.
export CARGO_TARGET_DIR="${UNDERSEA_WEB_TARGET_DIR:-$root/target/web}"
wasm="$CARGO_TARGET_DIR/wasm32-unknown-unknown/release/undersea_web.wasm"
targets=$(rustup target list --installed 2>/dev/null || true)
if grep -qx wasm32-unknown-unknown <<<"$targets"; then
  # An ordinary developer machine: the rustup target.
  cargo build --release --locked -p undersea-web --target wasm32-unknown-unknown
elif [ -x /usr/bin/cargo ] && [ -d /usr/lib/rustlib/src/rust/library ] && command -v wasm-ld >/dev/null 2>&1; then
  # Debian's web toolchain (rustc-web, cargo-web, rust-web-src, lld): std built from source.
  PATH=/usr/bin:$PATH RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER=wasm-ld \
    /usr/bin/cargo build --release --locked -p undersea-web --target wasm32-unknown-unknown -Zbuild-std=std,panic_abort
else
  echo "web/build.sh: no Rust toolchain for wasm32-unknown-unknown: run 'rustup target add wasm32-unknown-unknown'," >&2
  echo "  or on Debian 'apt-get install rustc-web cargo-web rust-web-src lld'" >&2
  exit 2
fi
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$want" ]; then
  echo "web/build.sh: wasm-bindgen-cli $want is needed (found: ${have:-none}): cargo install wasm-bindgen-cli --version $want" >&2
  exit 2
fi
# Whole or absent: build next to dist, then swap it in.
tmp=$(mktemp -d "$root/web/.dist.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
wasm-bindgen --target web --no-typescript --out-dir "$tmp/pkg" "$wasm"
cp web/index.html web/main.js "$tmp/"
# The scenes and the files they read (models, heightmaps: the page fetches them), not the
# scripts that made those: the checkout's tracked files (a copy without git: the folder).
if git ls-files --error-unmatch scenes/default.toml >/dev/null 2>&1; then
  git ls-files -z scenes | xargs -0 cp --parents -t "$tmp"
else
  cp -r scenes "$tmp/scenes"
fi
find "$tmp/scenes" -name '*.py' -delete
rm -rf web/dist
mv "$tmp" web/dist
trap - EXIT
raw=$(stat -c %s web/dist/pkg/undersea_web_bg.wasm)
gz=$(gzip -9 -c web/dist/pkg/undersea_web_bg.wasm | wc -c)
echo "web/dist: undersea_web_bg.wasm $((raw / 1024)) KiB raw, $((gz / 1024)) KiB gzip"
