#!/usr/bin/env bash
# Takes the viewer's screenshot (docs/img/viewer/viewer.png) from a real run: the bus
# hub, the simulator (KUKA iiwa), a target circling in front of it, the controller driving the arm with the
# ping-pong model fitted from examples/, and the viewer, shot in headless Chromium.
#   scripts/viewer_screenshot.sh [OUT.png] [ROBOT]
# With TASK=katana_brick (or hoap3_box, icub_pingpong) it shows what `make demo` does instead:
# the task taught in simulation, learned, and the arm driven to the task's target.
#   TASK=katana_brick scripts/viewer_screenshot.sh docs/img/viewer/katana_brick.png
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-docs/img/viewer/viewer.png}
ROBOT=${2:-kuka_iiwa}
PY=${PYTHON:-.venv/bin/python}
TMP=$(mktemp -d)
PORT=$($PY -c "import socket; s=socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])")
export ATTRACTOR_ZENOH_CONNECT=tcp/127.0.0.1:$PORT ATTRACTOR_LOG_LEVEL=WARNING
PIDS=()
cleanup() { for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done; wait; rm -rf "$TMP"; }
trap cleanup EXIT

if [ -n "${TASK:-}" ]; then
    ROBOT=$($PY -c "from shared.robots.tasks import get_task; print(get_task('$TASK').robot)")
    $PY -m shared.cli bus & PIDS+=($!)
    sleep 1
    $PY -m shared.cli simulator --task "$TASK" & PIDS+=($!)
    $PY -m shared.cli teach --task "$TASK" --out "$TMP/taught.mcap" >/dev/null
    $PY -m shared.cli demos-from-log "$TMP/taught.mcap" --robot "$ROBOT" --target-frame target \
        --out "$TMP/demos.csv" >/dev/null
    $PY -m shared.cli fit "$TMP/demos.csv" --out "$TMP/model.json" >/dev/null 2>&1
    $PY -m shared.cli tracker --task "$TASK" --scenario static & PIDS+=($!)
    $PY -m shared.cli controller --robot "$ROBOT" --model-file "$TMP/model.json" & PIDS+=($!)
    $PY -m shared.cli viewer --model-file "$TMP/model.json" --demos "$TMP/demos.csv" \
        --screenshot "$OUT" --screenshot-delay "${DELAY:-6}" --log-level INFO
    echo "wrote $OUT"
    exit 0
fi
$PY -m shared.cli fit examples/pingpong_3d.csv --out "$TMP/pingpong.json" >/dev/null 2>&1
# The strokes come at the target from -x, -y, -z of its frame: turning the frame half a turn
# about z brings them in from the robot's side of the target. The target circles in front
# of the arm; the arm follows it (the trail) and the field moves with it.
cat >"$TMP/target.json" <<JSON
{"kind": "circle", "center": [0.45, 0.05, 0.55], "radius": 0.18, "speed": 0.12,
 "normal": [1.0, 0.0, 0.0], "orientation": [0.0, 0.0, 1.0, 0.0]}
JSON
$PY -m shared.cli bus & PIDS+=($!)
sleep 1
$PY -m shared.cli simulator --robot "$ROBOT" & PIDS+=($!)
$PY -m shared.cli tracker --scenario "$TMP/target.json" & PIDS+=($!)
$PY -m shared.cli controller --robot "$ROBOT" --model-file "$TMP/pingpong.json" & PIDS+=($!)
$PY -m shared.cli viewer --model-file "$TMP/pingpong.json" --demos examples/pingpong_3d.csv \
    --screenshot "$OUT" --screenshot-delay "${DELAY:-8}" --log-level INFO
echo "wrote $OUT"
