#!/usr/bin/env bash
# Builds and runs every test of the workspace (GPU tests run on Mesa's software Vulkan driver
# where there is no GPU). Installs what is missing first (see setup.sh).
# Extra arguments go to `cargo test`, e.g. `scripts/test.sh -p glints-methods`.
# GLINTS_BLESS=1 rewrites the golden images instead of comparing with them.
# First it builds the browser page (scripts/web.sh build) for the browser test, installing
# chromium-headless-shell through apt where it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/setup.sh
export GLINTS_BACKEND=vulkan
log="$(mktemp)"
status=0

# --- The browser test (crates/glints-web/tests/browser.rs): headless Chromium with WebGPU on
# its bundled SwiftShader, and the page built into target/web/ by scripts/web.sh. ---
if ! command -v chromium-headless-shell >/dev/null 2>&1; then
    if can_apt; then
        say "installing chromium-headless-shell (the browser test runs the page in it)"
        apt_install chromium-headless-shell || say "apt-get install chromium-headless-shell failed; the browser test will fail in CI"
    else
        say "chromium-headless-shell not found: the browser test needs it (Debian: sudo apt-get install chromium-headless-shell)"
    fi
fi
web_t0=$(date +%s)
if ! bash scripts/web.sh build; then
    say "scripts/web.sh build failed: the browser page is not built (the browser test will fail in CI)"
    status=1
fi
say "browser build: $(( $(date +%s) - web_t0 )) s"
cargo test --workspace --locked --no-fail-fast --lib --bins --tests "$@" 2>&1 | tee "$log" || status=$?
# One closing line over every test binary.
totals=$(awk '/^test result:/ { for (i = 1; i < NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } } END { printf "%d passed, %d failed", p, f }' "$log")
rm -f "$log"
echo "tests: $totals"
exit "$status"
