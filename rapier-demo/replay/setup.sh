#!/usr/bin/env bash
# Makes the replay page runnable: three.js from the npm registry (pinned in package.json and
# package-lock.json) into replay/node_modules, and, unless --no-browser, Debian's chromium for
# the headless screenshot test. Idempotent: does nothing when both are there.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ ! -f "$here/node_modules/three/build/three.module.js" ]; then
  command -v npm >/dev/null || { echo "setup.sh: npm is required to install three.js" >&2; exit 1; }
  if [ -f "$here/package-lock.json" ]; then
    (cd "$here" && npm ci --no-audit --no-fund --silent)
  else
    (cd "$here" && npm install --no-audit --no-fund --silent)
  fi
fi
if [ "${1:-}" != "--no-browser" ] && ! command -v chromium >/dev/null; then
  if [ "$(id -u)" = "0" ]; then
    apt-get install -y chromium >/dev/null 2>&1 || { apt-get update >/dev/null && apt-get install -y chromium >/dev/null; }
  else
    echo "setup.sh: chromium is missing (apt-get install -y chromium as root)" >&2; exit 1
  fi
fi
