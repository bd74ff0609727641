#!/bin/sh
# tools/test-deps.sh — test-only dependencies of the http suite (idempotent): Debian's chromium
# and firefox-esr for the headless web-viewer tests, and playwright-core (chromium) and
# puppeteer-core (firefox, over WebDriver BiDi), pinned by clients/web/test's package-lock.json,
# to drive them. Neither npm package downloads a browser. Build dependencies live in tools/setup.sh.
set -eu
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "test-deps: installing chromium"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium
fi
if [ ! -x /usr/bin/firefox-esr ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "test-deps: installing firefox-esr"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends firefox-esr
fi
if ! command -v npm >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
nm=clients/web/test/node_modules
if [ ! -d $nm/playwright-core ] || [ ! -d $nm/puppeteer-core ]; then
  echo "test-deps: installing playwright-core and puppeteer-core"
  (cd clients/web/test && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund --ignore-scripts)
fi
