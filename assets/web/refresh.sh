#!/usr/bin/env bash
# Refreshes three.min.js (the 3-D library inside every HTML replay) from npm: three at the
# version below, bundled with esbuild into one classic script that sets the global THREE, with
# only what three-entry.js names. `cargo build` never runs this: the bundle is committed.
set -euo pipefail
cd "$(dirname "$0")"
THREE_VERSION=0.188.0
ESBUILD_VERSION=0.28.2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
npm install --prefix "$work" --no-audit --no-fund --silent \
    "three@$THREE_VERSION" "esbuild@$ESBUILD_VERSION"
cp three-entry.js "$work/entry.js"
"$work/node_modules/.bin/esbuild" "$work/entry.js" --bundle --minify --format=iife \
    --global-name=THREE --legal-comments=none --target=es2020 --outfile=three.min.js
cp "$work/node_modules/three/LICENSE" THREE-LICENSE
echo "three $THREE_VERSION (npm), bundled by esbuild $ESBUILD_VERSION from three-entry.js" > THREE-VERSION
# The bundle is inlined in a <script>: nothing in it may end or open one.
if grep -q -i -E '</script|<script|<!--' three.min.js; then
    echo "three.min.js holds a script tag or comment opener: it cannot be inlined" >&2
    exit 1
fi
ls -l three.min.js
