#!/usr/bin/env bash
# Idempotent set-up for Ray Tree Lab. Fast when everything is already present.
#   bash scripts/setup.sh            # Rust wasm target, wasm-bindgen-cli, npm packages
#   bash scripts/setup.sh --browser  # ... and Debian's Chromium for the Playwright tests
set -euo pipefail
cd "$(dirname "$0")/.."

want_browser=0
for arg in "$@"; do
  case "$arg" in
    --browser) want_browser=1 ;;
    *) echo "setup.sh: unknown argument: $arg" >&2; exit 2 ;;
  esac
done

say() { printf '[setup] %s\n' "$*"; }

# --- Rust toolchain ---------------------------------------------------------
if [ -f "$HOME/.cargo/env" ]; then
  # shellcheck disable=SC1091
  . "$HOME/.cargo/env"
fi
export PATH="$HOME/.cargo/bin:$PATH"
if ! command -v cargo >/dev/null 2>&1; then
  echo "[setup] cargo not found: install Rust (https://rustup.rs) and re-run." >&2
  exit 1
fi
if command -v rustup >/dev/null 2>&1; then
  if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    say "adding Rust target wasm32-unknown-unknown"
    rustup target add wasm32-unknown-unknown
  fi
  for comp in rustfmt clippy; do
    if ! rustup component list --installed 2>/dev/null | grep -q "^$comp"; then
      say "adding Rust component $comp"
      rustup component add "$comp"
    fi
  done
fi

# --- wasm-bindgen-cli, exactly the version Cargo.lock records ----------------
wb_version=""
if [ -f wasm-core/Cargo.lock ]; then
  wb_version=$(awk '
    /^\[\[package\]\]/ { in_pkg = 1; name = ""; next }
    in_pkg && /^name = / { gsub(/"/, "", $3); name = $3; next }
    in_pkg && /^version = / && name == "wasm-bindgen" { gsub(/"/, "", $3); print $3; exit }
  ' wasm-core/Cargo.lock)
fi
if [ -z "$wb_version" ]; then
  # No lock file yet: fall back to the exact pin in the wasm crate's manifest.
  wb_version=$(sed -n 's/^wasm-bindgen *= *"=\{0,1\}\([0-9.]*\)".*/\1/p' wasm-core/wasm/Cargo.toml | head -n1)
fi
if [ -z "$wb_version" ]; then
  echo "[setup] cannot find the wasm-bindgen version in wasm-core/Cargo.lock or wasm-core/wasm/Cargo.toml" >&2
  exit 1
fi
# Another shell may already be installing it: wait rather than start a second build.
while pgrep -f "cargo install.*wasm-bindgen-cli" >/dev/null 2>&1; do
  say "waiting for a wasm-bindgen-cli install already in progress"
  sleep 10
done
have_wb=""
if command -v wasm-bindgen >/dev/null 2>&1; then
  have_wb=$(wasm-bindgen --version | awk '{print $2}')
fi
if [ "$have_wb" != "$wb_version" ]; then
  say "installing wasm-bindgen-cli $wb_version (found: ${have_wb:-none}); this takes a few minutes once"
  cargo install --locked wasm-bindgen-cli --version "$wb_version"
fi

# --- npm packages -------------------------------------------------------------
if [ ! -d node_modules ] || [ package-lock.json -nt node_modules ]; then
  say "npm ci"
  npm ci --no-audit --no-fund
  touch node_modules
fi

# --- Chromium for Playwright (Debian's; never a downloaded browser) ----------
if [ "$want_browser" = 1 ]; then
  if [ ! -x /usr/bin/chromium ]; then
    if [ "$(id -u)" != 0 ]; then
      echo "[setup] /usr/bin/chromium is missing; run as root: apt-get update && apt-get install -y chromium" >&2
      exit 1
    fi
    say "installing Debian's chromium"
    if ! apt-get install -y chromium; then
      apt-get update
      apt-get install -y chromium
    fi
  fi
fi
say "ok"
