#!/usr/bin/env bash
# Builds and runs every test of the workspace (GPU tests run on Mesa's software Vulkan driver
# where there is no GPU). Installs what is missing first (see setup.sh).
# Extra arguments go to `cargo test`, e.g. `scripts/test.sh -p glints-methods`.
# GLINTS_BLESS=1 rewrites the golden images instead of comparing with them.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh
export GLINTS_BACKEND=vulkan
log="$(mktemp)"
status=0
cargo test --workspace --locked --no-fail-fast --lib --bins --tests "$@" 2>&1 | tee "$log" || status=$?
# One closing line over every test binary.
totals=$(awk '/^test result:/ { for (i = 1; i < NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } } END { printf "%d passed, %d failed", p, f }' "$log")
rm -f "$log"
echo "tests: $totals"
exit "$status"
