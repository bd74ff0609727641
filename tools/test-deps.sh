#!/bin/sh
# tools/test-deps.sh — test-only dependencies of the http suite (idempotent): Debian's chromium
# for the headless web-viewer test, and playwright-core (pinned by clients/web/test's
# package-lock.json) to drive it. Build dependencies live in tools/setup.sh.
set -eu
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "test-deps: installing chromium"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium
fi
if ! command -v npm >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
if [ ! -d clients/web/test/node_modules/playwright-core ]; then
  echo "test-deps: installing playwright-core"
  (cd clients/web/test && npm ci --no-audit --no-fund --ignore-scripts)
fi
