#!/usr/bin/env bash
# Everything `npm test` runs, in order; stops at the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

step() { printf '\n\033[1m== %s\033[0m\n' "$*"; }

step "set-up"
bash scripts/setup.sh --browser

step "cargo fmt --check"
(cd wasm-core && cargo fmt --all --check)
step "cargo clippy"
(cd wasm-core && cargo clippy --workspace --all-targets -- -D warnings)
# The f64 reference build (`--features f64`, the accuracy reference of `npm run bench`) must keep
# compiling and stay lint-clean too; its `x as Real` casts, needed in the f32 build, are no-ops
# there, hence the one lint allowed.
step "cargo clippy (f64 reference build)"
(cd wasm-core && cargo clippy --features f64 --all-targets -- -D warnings -A clippy::unnecessary_cast)
step "cargo test --release"
(cd wasm-core && cargo test --release)

step "wasm build"
bash scripts/build-wasm.sh
step "CLI build (reference images for the e2e tests)"
cargo build --release --manifest-path wasm-core/Cargo.toml --bin raytree

step "lesson:check (the built-in lessons and the example pack, on the CLI's trees; ~2 s)"
node scripts/lesson-check.mjs --quiet lessons examples/lesson-pack

step "tsc --noEmit"
npx tsc --noEmit
step "biome check"
npx biome check .
step "vitest"
npx vitest run
step "vite build"
npx vite build
step "playwright"
npx playwright test
