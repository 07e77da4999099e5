#!/usr/bin/env bash
# Render an HTML report of motionforms in headless Chromium (Debian: apt-get install chromium)
# and save a screenshot:  bench/render_report.sh REPORT_DIR/index.html out.png
set -euo pipefail
page=$(realpath "$1"); out=${2:-report.png}
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$(mktemp -d)" --window-size=1200,2400 --screenshot="$out" "file://$page"
echo "$out"
