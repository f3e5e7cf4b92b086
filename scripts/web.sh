#!/usr/bin/env bash
# The browser build (crates/glints-web): builds the page into target/web/ (index.html,
# glints_web.js, glints_web_bg.wasm) and serves it on 127.0.0.1.
#   scripts/web.sh           build, then serve on port 8000 (GLINTS_WEB_PORT=N for another)
#   scripts/web.sh build     build only (what scripts/test.sh runs before the browser test)
# GLINTS_WEB_PROFILE=dev builds with the dev profile instead of `web` (Cargo.toml: opt-level "z",
# no debug info): a faster build of a larger .wasm, for working on the page.
# Installs what is missing: the wasm32-unknown-unknown target (rustup) and wasm-bindgen-cli at
# exactly the version of the wasm-bindgen crate in Cargo.lock (cargo install); the JS glue and
# the .wasm must come from the same wasm-bindgen version. wasm-opt is used only if present.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-serve}"
case "$mode" in serve|build) ;; *) echo "usage: scripts/web.sh [serve|build]" >&2; exit 2 ;; esac
say() { echo "glints web: $*" >&2; }

if ! command -v cargo >/dev/null 2>&1; then
    [ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
fi
if ! command -v cargo >/dev/null 2>&1; then
    say "no Rust toolchain; run scripts/setup.sh's install (scripts/test.sh or scripts/demo.sh do) or see https://rustup.rs"
    exit 1
fi

# --- the wasm target ---
if ! rustc --print target-libdir --target wasm32-unknown-unknown >/dev/null 2>&1 || \
   [ ! -d "$(rustc --print target-libdir --target wasm32-unknown-unknown 2>/dev/null)" ]; then
    if command -v rustup >/dev/null 2>&1; then
        say "adding the Rust target wasm32-unknown-unknown"
        rustup target add wasm32-unknown-unknown >&2
    else
        say "the Rust target wasm32-unknown-unknown is missing and there is no rustup to add it;"
        say "install Rust with rustup (https://rustup.rs), then run this again"
        exit 1
    fi
fi

# --- wasm-bindgen-cli at the version of the wasm-bindgen crate in Cargo.lock ---
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if [ -z "$want" ]; then
    say "Cargo.lock has no wasm-bindgen crate; was crates/glints-web removed from the workspace?"
    exit 1
fi
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$want" ]; then
    say "installing wasm-bindgen-cli $want (found: ${have:-none}); this builds it, a few minutes"
    # --locked where the registry has every locked version; else the newest compatible ones.
    nice cargo install wasm-bindgen-cli --version "=$want" --locked >&2 || \
        nice cargo install wasm-bindgen-cli --version "=$want" --force >&2 || {
            say "cargo install wasm-bindgen-cli --version =$want failed (see above)"; exit 1; }
    have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
    if [ "$have" != "$want" ]; then
        say "wasm-bindgen on PATH is ${have:-missing}, not $want; put ~/.cargo/bin first on PATH"
        exit 1
    fi
fi

# --- build ---
t0=$(date +%s)
profile="${GLINTS_WEB_PROFILE:-web}"
case "$profile" in dev) dir=debug ;; *) dir="$profile" ;; esac
nice cargo build --locked -p glints-web --lib --target wasm32-unknown-unknown --profile "$profile" >&2
out=target/web
rm -rf "$out.tmp" && mkdir -p "$out.tmp"
wasm-bindgen --target web --no-typescript --out-dir "$out.tmp" "target/wasm32-unknown-unknown/$dir/glints_web.wasm"
if command -v wasm-opt >/dev/null 2>&1; then
    wasm-opt -Oz --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext --enable-mutable-globals \
        "$out.tmp/glints_web_bg.wasm" -o "$out.tmp/glints_web_bg.opt.wasm" && mv "$out.tmp/glints_web_bg.opt.wasm" "$out.tmp/glints_web_bg.wasm"
fi
cp crates/glints-web/web/index.html "$out.tmp/"
rm -rf "$out" && mv "$out.tmp" "$out"
bytes=$(stat -c %s "$out/glints_web_bg.wasm")
gz=$(gzip -9c "$out/glints_web_bg.wasm" | wc -c)
say "built $out/ ($profile profile) in $(( $(date +%s) - t0 )) s: glints_web_bg.wasm $bytes bytes ($gz gzipped)"

[ "$mode" = build ] && exit 0

# --- serve ---
port="${GLINTS_WEB_PORT:-8000}"
if ! command -v python3 >/dev/null 2>&1; then
    if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-minimal >&2
    else
        say "serving needs python3 (Debian/Ubuntu: sudo apt-get install python3-minimal), or serve $out/ with any static server"
        exit 1
    fi
fi
if ! python3 -c "import socket; s = socket.socket(); s.bind(('127.0.0.1', $port))" 2>/dev/null; then
    say "port $port on 127.0.0.1 is taken; choose another with GLINTS_WEB_PORT=N"
    exit 1
fi
echo "glints web: open http://127.0.0.1:$port/ in a browser with WebGPU (Ctrl-C stops the server)"
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory "$out" >/dev/null 2>&1
