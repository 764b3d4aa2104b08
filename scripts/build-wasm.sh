#!/usr/bin/env bash
# Builds the tracer core to wasm and generates the JS bindings into web/src/wasm-pkg/ (git-ignored).
# Skips both steps when the output is newer than every input.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

out=web/src/wasm-pkg
wasm=wasm-core/target/wasm32-unknown-unknown/release/raytree_wasm.wasm
stamp="$out/.built"

newest_input=$(find wasm-core/src wasm-core/wasm/src wasm-core/Cargo.toml wasm-core/wasm/Cargo.toml wasm-core/Cargo.lock \
  -type f -newer "$stamp" -print -quit 2>/dev/null || true)
if [ -f "$stamp" ] && [ -z "$newest_input" ] && [ -f "$out/raytree_wasm_bg.wasm" ]; then
  echo "[build-wasm] up to date"
  exit 0
fi

echo "[build-wasm] cargo build --release --target wasm32-unknown-unknown -p raytree-wasm"
(cd wasm-core && cargo build --release --target wasm32-unknown-unknown -p raytree-wasm)
echo "[build-wasm] wasm-bindgen --target web → $out"
rm -rf "$out.tmp"
wasm-bindgen --target web --out-dir "$out.tmp" --out-name raytree_wasm "$wasm"
rm -rf "$out"
mv "$out.tmp" "$out"
touch "$stamp"
ls -l "$out"
