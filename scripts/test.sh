#!/usr/bin/env bash
# Builds and runs every test of the workspace (GPU tests run on Mesa's software Vulkan driver
# where there is no GPU). Installs what is missing first (see setup.sh).
# Extra arguments go to `cargo test`, e.g. `scripts/test.sh -p glints-methods`.
# GLINTS_BLESS=1 rewrites the golden images instead of comparing with them.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh
export GLINTS_BACKEND=vulkan
cargo test --workspace --locked "$@"
