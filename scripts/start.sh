#!/usr/bin/env bash
# npm start: install what is missing, build the wasm core, and serve the app with the default lesson.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build-wasm.sh
host="${HOST:-127.0.0.1}"
port="${PORT:-5173}"
echo
echo "  Ray Tree Lab: open http://${host}:${port}/  (Ctrl+C to stop)"
echo
exec npx vite --host "$host" --port "$port" --strictPort
