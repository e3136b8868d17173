#!/bin/sh
# ctest wrapper for the three.js checks: SKIP (77) without node, npm or
# Chromium; otherwise installs the pinned packages (npm ci) into a work
# directory in the build tree and runs SCRIPT (run.mjs or export.mjs) there.
#   check.sh SOURCE_DIR WORK_DIR SCRIPT [ARGS...]
set -eu
src=$1 work=$2 script=$3
shift 3
for p in node npm; do
  command -v "$p" >/dev/null 2>&1 || { echo "SKIP: $p is not installed"; exit 77; }
done
chromium=${CHROMIUM:-/usr/bin/chromium}
[ -x "$chromium" ] || { echo "SKIP: no Chromium at $chromium"; exit 77; }
mkdir -p "$work"
cp "$src/package.json" "$src/package-lock.json" "$src/harness.mjs" "$src/run.mjs" "$src/export.mjs" \
   "$src/render.mjs" "$src/page.html" "$src/export.html" "$src/render.html" "$src/dim.json" \
   "$src/dim-two-side.json" "$work/"
cd "$work"
# npm ci only when the lock file changed since the last install.
if ! cmp -s package-lock.json node_modules/.litbake-lock 2>/dev/null; then
  npm ci --no-audit --no-fund --loglevel=error
  cp package-lock.json node_modules/.litbake-lock
fi
exec node "$script" "$@"
