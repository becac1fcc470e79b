#!/usr/bin/env bash
# The demo (README, Quick start): on Debian 12, as root or with sudo, from a
# clean clone. Installs missing packages, builds viwidd and viwid (Release, in
# build-demo), starts viwidd with its DEFAULT configuration (only its runtime
# and state directories are placed in the demo's output directory), simulates
# the paper's office with RAW CSI, replays it through the daemon as fast as
# the daemon takes it, records the corrected poses, stops the daemon, and
# prints the accuracy of viwid beside the odometry alone, the daemon's CPU
# time and peak memory, and where the plots are.
#
#   ./deploy/demo.sh          the demo
#   ./deploy/demo.sh --view   also `viwid view` in the browser: the run unfolds live
#                             at the printed URL, and the view stays up after the
#                             demo (with the run's final state) until Ctrl-C
#
#   VIWID_DEMO_DIR   output directory (default: demo-output in the repository)
#   VIWID_VIEW_LISTEN  where --view serves the page (default: 127.0.0.1:8080)
#   BUILD_DIR        build directory (default: build-demo)
#   VIWID_DEMO_SEED  simulation seed (default: 1)
#
# Raw CSI is simulated at 20 MHz (52 data tones) and 20 packets/s per AP:
# 4 APs x 23 min = ~110k packets, ~200 MB, ~17 s to synthesize on one core.
# 80 MHz (234 tones) would cost ~4.5x the synthesis time and recording size
# (~95 s, 840 MB) for no gain in the demo: PCAB's covariance sums packets, and
# the frontend emits 10 bearings/s per AP from 0.5 s windows, which ~10
# packets (half of them above the -65 dBm RSSI filter) fill.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD

VIEW=0
for arg in "$@"; do
  case "$arg" in
    --view) VIEW=1 ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo.sh: unknown option $arg (see --help)" >&2; exit 2 ;;
  esac
done
VIEW_LISTEN=${VIWID_VIEW_LISTEN:-127.0.0.1:8080}

OUT=${VIWID_DEMO_DIR:-$ROOT/demo-output}
BUILD_DIR=${BUILD_DIR:-$ROOT/build-demo}
SEED=${VIWID_DEMO_SEED:-1}

t_start=$(date +%s.%N)
step() { printf '\n== %s\n' "$*"; }
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

step "dependencies"
./deploy/install-deps.sh

step "build (Release, $BUILD_DIR)"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DVIWID_BUILD_TESTS=OFF \
  -DVIWID_BUILD_BENCHMARKS=OFF >"$BUILD_DIR.configure.log" 2>&1 ||
  { cat "$BUILD_DIR.configure.log"; exit 1; }
cmake --build "$BUILD_DIR" --target viwidd viwid -j"$(nproc)"
VIWIDD=$BUILD_DIR/daemon/viwidd
VIWID=$BUILD_DIR/clients/tool/viwid
t_built=$(date +%s.%N)

rm -rf "$OUT"
mkdir -p "$OUT/run" "$OUT/state"
RUN=(--runtime-dir "$OUT/run")

DAEMON_PID=
RECORD_PID=
VIEW_PID=
cleanup() {
  [[ -n "$VIEW_PID" ]] && kill "$VIEW_PID" 2>/dev/null || true
  [[ -n "$RECORD_PID" ]] && kill "$RECORD_PID" 2>/dev/null || true
  [[ -n "$DAEMON_PID" ]] && kill "$DAEMON_PID" 2>/dev/null || true
}
trap cleanup EXIT

step "simulate the office with raw CSI (seed $SEED)"
t0=$(date +%s.%N)
"$VIWID" simulate --scenario office --csi --csi-rate 20 --csi-bandwidth 20 --seed "$SEED" \
  --output "$OUT/office.viwidrec"
echo "(simulated in $(since "$t0") s)"

step "start viwidd with its default configuration"
"$VIWIDD" --runtime_dir "$OUT/run" --state_dir "$OUT/state" >"$OUT/viwidd.log" 2>&1 &
DAEMON_PID=$!
for _ in $(seq 100); do
  "$VIWID" status "${RUN[@]}" --timeout-ms 200 >/dev/null 2>&1 && break
  kill -0 "$DAEMON_PID" 2>/dev/null || { cat "$OUT/viwidd.log"; exit 1; }
  sleep 0.1
done
echo "viwidd running (pid $DAEMON_PID), sockets in $OUT/run, log $OUT/viwidd.log"

if ((VIEW)); then
  step "viwid view: the browser view of the daemon"
  "$VIWID" view "${RUN[@]}" --listen "$VIEW_LISTEN" --url-file "$OUT/view.url" \
    >"$OUT/view.log" 2>&1 &
  VIEW_PID=$!
  for _ in $(seq 100); do [[ -f "$OUT/view.url" ]] && break; sleep 0.1; done
  [[ -f "$OUT/view.url" ]] || { cat "$OUT/view.log"; exit 1; }
  echo "open $(cat "$OUT/view.url") in a browser (the run unfolds there)"
  sleep 3  # time to open it before the replay starts
fi

step "record what viwidd publishes, replay the recording as fast as it takes it"
"$VIWID" record "${RUN[@]}" --bearings --output "$OUT/viwid.viwidrec" --tum "$OUT/viwid.tum" \
  --ready-file "$OUT/record.ready" >"$OUT/record.log" 2>&1 &
RECORD_PID=$!
for _ in $(seq 100); do [[ -f "$OUT/record.ready" ]] && break; sleep 0.1; done
[[ -f "$OUT/record.ready" ]] || { echo "record: no message from the daemon"; exit 1; }
t0=$(date +%s.%N)
"$VIWID" replay "$OUT/office.viwidrec" --fast "${RUN[@]}"
replay_s=$(since "$t0")
"$VIWID" map export "$OUT/viwid_aps.csv" "${RUN[@]}"
sleep 0.5  # the last poses are on their way to the recorder
kill -INT "$RECORD_PID"
wait "$RECORD_PID"
RECORD_PID=
cat "$OUT/record.log"

# The daemon's CPU time and peak memory, from /proc, before it stops.
ticks=$(getconf CLK_TCK)
read -r utime stime < <(awk '{ print $14, $15 }' "/proc/$DAEMON_PID/stat")
cpu_s=$(awk -v u="$utime" -v s="$stime" -v t="$ticks" 'BEGIN { printf "%.1f", (u + s) / t }')
peak_kb=$(awk '/^VmHWM:/ { print $2 }' "/proc/$DAEMON_PID/status")
"$VIWID" status "${RUN[@]}" --json >"$OUT/viwidd_status.json"

step "stop viwidd"
kill -TERM "$DAEMON_PID"
wait "$DAEMON_PID" || true
DAEMON_PID=
echo "stopped; AP map checkpoint in $OUT/state"

step "accuracy: viwid (online, as published) vs odometry alone"
"$VIWID" eval --groundtruth "$OUT/office.groundtruth.tum" --estimate "$OUT/viwid.tum" \
  --odometry "$OUT/office.odometry.tum" --aps-truth "$OUT/office.aps.csv" \
  --aps "$OUT/viwid_aps.csv" --json "$OUT/eval.json" --plots "$OUT/plots"

data_s=$(awk 'NR == 1 { a = $1 } { b = $1 } END { printf "%.0f", b - a }' "$OUT/office.groundtruth.tum")
step "summary"
printf 'data: %s s of simulated office (odometry 20 Hz, 4 APs x 20 CSI packets/s at 20 MHz)\n' "$data_s"
printf 'replay through viwidd: %s s\n' "$replay_s"
printf 'viwidd CPU time: %s s (%s%% of one core, had the data come in real time), peak memory (VmHWM): %.1f MB\n' \
  "$cpu_s" "$(awk -v c="$cpu_s" -v d="$data_s" 'BEGIN { printf "%.2f", 100 * c / d }')" \
  "$(awk -v k="$peak_kb" 'BEGIN { print k / 1024 }')"
printf 'plots: %s/plots/{trajectory,error_over_time,error_cdf}.png\n' "$OUT"
printf 'files: %s (recording, ground truth, poses viwid.tum, AP map, eval.json)\n' "$OUT"
printf 'demo time after the build: %s s\n' "$(since "$t_built")"
printf 'the run in the browser, with ground truth and a time slider:\n  %s view %s --groundtruth %s\n' \
  "$VIWID" "$OUT/viwid.viwidrec" "$OUT/office.groundtruth.tum"

if ((VIEW)); then
  step "viwid view stays up with the run's final state: $(cat "$OUT/view.url") (Ctrl-C to end)"
  trap - EXIT
  wait "$VIEW_PID" || true
  cat "$OUT/view.log"
fi
