#!/usr/bin/env bash
# Builds the tracer core to wasm and generates the JS bindings into web/src/wasm-pkg/ and, with
# +simd128, into web/src/wasm-pkg-simd/ (both git-ignored).
# Skips both steps when the output is newer than every input.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

# Two builds of the same code: plain wasm (every browser) and wasm with the simd128 feature
# (chosen at run time by the worker when the browser validates a v128 instruction). Each has its
# own cargo target dir so the two never invalidate each other.
build_one() {
  local name=$1 out=$2 target_dir=$3 rustflags=$4
  local wasm="wasm-core/$target_dir/wasm32-unknown-unknown/release/raytree_wasm.wasm"
  local stamp="$out/.built"
  local newest_input
  newest_input=$(find wasm-core/src wasm-core/wasm/src wasm-core/Cargo.toml wasm-core/wasm/Cargo.toml wasm-core/Cargo.lock \
    -type f -newer "$stamp" -print -quit 2>/dev/null || true)
  if [ -f "$stamp" ] && [ -z "$newest_input" ] && [ -f "$out/raytree_wasm_bg.wasm" ]; then
    echo "[build-wasm] $name: up to date"
    return 0
  fi
  echo "[build-wasm] $name: RUSTFLAGS='$rustflags' cargo build --release --target wasm32-unknown-unknown -p raytree-wasm --target-dir $target_dir"
  (cd wasm-core && RUSTFLAGS="$rustflags" cargo build --release --target wasm32-unknown-unknown -p raytree-wasm --target-dir "$target_dir")
  echo "[build-wasm] $name: wasm-bindgen --target web → $out"
  rm -rf "$out.tmp"
  wasm-bindgen --target web --out-dir "$out.tmp" --out-name raytree_wasm "$wasm"
  rm -rf "$out"
  mv "$out.tmp" "$out"
  touch "$out/.built"
  ls -l "$out"
}

build_one plain web/src/wasm-pkg target ""
build_one simd web/src/wasm-pkg-simd target/wasm-simd "-C target-feature=+simd128"
