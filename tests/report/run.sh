#!/usr/bin/env bash
# report.html in a real browser: `granlift reproduce` on tests/report/tiny.toml (a sweep of
# seconds), then headless Chromium loads the page and its own script counts the figures that
# decoded (docs/reproduction.md, "What it writes"); the check passes when every figure loaded and there is
# at least one. Installs Debian's chromium with apt-get when no chromium is on the PATH (needs
# root). GRANLIFT_BIN: the binary [default: target/release/granlift].
set -euo pipefail
cd "$(dirname "$0")/../.."
bin="${GRANLIFT_BIN:-$PWD/target/release/granlift}"
browser="$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)"
if [ -z "$browser" ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "report.html check: no chromium on the PATH, and installing it needs root (apt-get install chromium)"
    exit 1
  fi
  echo "installing chromium (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends chromium >/dev/null
  browser="$(command -v chromium)"
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
if ! "$bin" reproduce --quiet --jobs 2 --sweep tests/report/tiny.toml --out "$work/out" >"$work/reproduce.log" 2>&1; then
  echo "report.html check: granlift reproduce failed:"
  cat "$work/reproduce.log"
  exit 1
fi
page="$work/out/report.html"
[ -s "$page" ] || { echo "report.html was not written"; cat "$work/reproduce.log"; exit 1; }
# The page's script runs on load and sets data-loaded / data-total on #figures-check.
dom="$(timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage \
  --user-data-dir="$work/profile" --virtual-time-budget=10000 --dump-dom "file://$page" 2>"$work/browser.log" || true)"
check="$(printf '%s' "$dom" | grep -o '<p id="figures-check"[^>]*>[^<]*' || true)"
loaded="$(printf '%s' "$check" | sed -n 's/.*data-loaded="\([0-9]*\)".*/\1/p')"
total="$(printf '%s' "$check" | sed -n 's/.*data-total="\([0-9]*\)".*/\1/p')"
if [ -z "$check" ] || [ -z "$loaded" ] || [ -z "$total" ]; then
  echo "report.html: the browser's DOM has no figures check (did the page load?)"
  tail -20 "$work/browser.log"
  exit 1
fi
echo "report.html in $("$browser" --version 2>/dev/null | head -1): ${check##*>}"
if [ "$total" -eq 0 ] || [ "$loaded" -ne "$total" ]; then
  echo "report.html: $loaded of $total figures loaded"
  exit 1
fi
