#!/bin/bash
# The first screen of an .rrd in rerun's web viewer (the rerun binary of the venv's rerun-sdk) rendered
# by headless Chromium with software WebGL (SwiftShader); see docs/rerun.md.
# usage: tools/rerun_screenshot.sh FILE.rrd OUT_PREFIX [INTERVAL_S=6] [TOTAL_S=120] [WIDTH=1920] [HEIGHT=1080]
# needs: chromium, node >= 20 (its --experimental-websocket); ports 19877 (gRPC), 19091 (web), 19222 (CDP)
set -e
RRD=$1; PREFIX=$2; INT=${3:-6}; TOT=${4:-120}; W=${5:-1920}; H=${6:-1080}
GRPC=19877; WEB=19091; CDP=19222
HERE=$(cd "$(dirname "$0")/.." && pwd)
RERUN=$("$HERE/.venv/bin/python" -c 'import rerun_cli, os; print(os.path.join(os.path.dirname(rerun_cli.__file__), "rerun"))')
PROFILE=$(mktemp -d)
"$RERUN" --serve-web "$RRD" --port $GRPC --web-viewer-port $WEB > "$PROFILE/serve.log" 2>&1 &
SERVER=$!
sleep 2
URL="http://127.0.0.1:$WEB/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A$GRPC%2Fproxy"
setsid chromium --headless=new --no-sandbox --use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader \
  --ignore-gpu-blocklist --disable-crash-reporter --disable-breakpad --window-size=$W,$H --hide-scrollbars \
  --remote-debugging-port=$CDP --user-data-dir="$PROFILE/chromium" about:blank > "$PROFILE/chromium.log" 2>&1 &
BROWSER=$!
node --experimental-websocket "$HERE/tools/rerun_screenshot.js" $CDP "$URL" "$PREFIX" $INT $TOT $W $H 2>&1 \
  | grep -v ExperimentalWarning || true
kill -- -$BROWSER 2>/dev/null || true
kill $SERVER 2>/dev/null || true
wait 2>/dev/null || true
rm -rf "$PROFILE"
