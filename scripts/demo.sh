#!/usr/bin/env bash
# Builds the release binary and runs the main job: `glints compare` on the built-in
# comparison scene, every method side by side in compare.png, with a table of GPU times.
# Installs what is missing first (see setup.sh). Extra arguments go to `glints compare`.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh
cargo build --release --locked -p glints
./target/release/glints compare --out compare.png "$@"
