#!/usr/bin/env bash
# The performance report (issue 8): builds the benchmark targets (Release),
# runs the CSI frontend, estimator and daemon benchmarks, a fast replay of a
# 25-minute recording and the soak, and writes docs/perf/report.md (every
# figure beside its DESIGN §7 target, met / not met) and docs/perf/report.json.
#
#   deploy/perf-report.sh [--quick] [--build-dir DIR] [--out DIR]
#
# Full: ~25-35 min on the 2-core development VM (the daemon benchmark alone is
# 3 x 5 min at the real-time rate, the soak 3 h of data). --quick: fewer
# repetitions, shorter runs, a 30-minute soak: ~5 min; its figures are
# indicative only (the report says which mode produced it).
#
# These machines are shared and noisy: every timing is the median of
# repetitions where a benchmark repeats, everything runs under `nice`, and the
# load average is recorded beside the figures.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD

MODE=full
BUILD_DIR=$ROOT/build-perf
OUT=$ROOT/docs/perf
while [[ $# -gt 0 ]]; do
  case $1 in
    --quick) MODE=quick ;;
    --build-dir) BUILD_DIR=$2; shift ;;
    --out) OUT=$2; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done

if [[ $MODE == full ]]; then
  CSI_REPS=9 CSI_MIN_TIME=0.5 CSI_TRIALS=300
  LAT_REPS=5 ACC_SEEDS=5
  DAEMON_REPS=3 DAEMON_S=300
  SOAK=(--duration_s 10800 --slice_s 600 --warmup_s 1800)
else
  CSI_REPS=3 CSI_MIN_TIME=0.1 CSI_TRIALS=60
  LAT_REPS=1 ACC_SEEDS=1
  DAEMON_REPS=1 DAEMON_S=60
  SOAK=(--duration_s 1800 --slice_s 300 --warmup_s 600)
fi
RAW=$BUILD_DIR/perf-raw
mkdir -p "$RAW" "$OUT"
RUN=(nice -n 10)
: >"$RAW/load.txt"
step() {
  printf '\n== %s\n' "$*" >&2
  printf '%s: %s\n' "${*%% (*}" "$(cut -d' ' -f1 /proc/loadavg)" >>"$RAW/load.txt"
}

step "build (Release, $BUILD_DIR)"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DVIWID_BUILD_TESTS=ON \
  -DVIWID_BUILD_BENCHMARKS=ON >"$RAW/configure.log" 2>&1 || { cat "$RAW/configure.log"; exit 1; }
"${RUN[@]}" cmake --build "$BUILD_DIR" -j"$(nproc)" --target viwidd viwid csi_bench csi_accuracy \
  viwid_bench_estimator_latency viwid_bench_estimator_accuracy daemon_bench viwid_soak
B=$BUILD_DIR/test/bench
git rev-parse --short HEAD >"$RAW/commit" 2>/dev/null || echo unknown >"$RAW/commit"

step "CSI frontend throughput (csi_bench, $CSI_REPS interleaved repetitions)"
"${RUN[@]}" "$B/csi_frontend/csi_bench" \
  --benchmark_filter='BM_(Covariance|PcabPerPacket|Fft2dPerPacket|Fft2dAllDelaysPerPacket)/' \
  --benchmark_repetitions=$CSI_REPS --benchmark_min_time=$CSI_MIN_TIME \
  --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true \
  --benchmark_format=json --benchmark_out="$RAW/csi_bench.json" >/dev/null

step "CSI frontend accuracy (csi_accuracy, $CSI_TRIALS trials per regime)"
"${RUN[@]}" "$B/csi_frontend/csi_accuracy" --trials $CSI_TRIALS --json "$RAW/csi_accuracy.json" \
  >"$RAW/csi_accuracy.txt"

step "estimator update latency (20 s window, 4 and 8 APs, $LAT_REPS repetitions)"
"${RUN[@]}" "$B/estimator/viwid_bench_estimator_latency" \
  --benchmark_filter='BM_UpdateLatency/window_s:20/aps:(4|8)/iters:0/places:1/' \
  --benchmark_repetitions=$LAT_REPS --benchmark_format=json \
  --benchmark_out="$RAW/estimator_latency.json" >/dev/null

step "estimator accuracy (office 23 min, vio + wheel, square array, $ACC_SEEDS seeds)"
"${RUN[@]}" "$B/estimator/viwid_bench_estimator_accuracy" --array square --configs viwid \
  --seeds $ACC_SEEDS --json "$RAW/estimator_accuracy.json" >"$RAW/estimator_accuracy.txt"

step "daemon at the real-time rate: 100 Hz odometry + 4 APs x 100 CSI/s at 80 MHz ($DAEMON_REPS x $DAEMON_S s)"
for i in $(seq "$DAEMON_REPS"); do
  "${RUN[@]}" "$B/daemon/daemon_bench" --duration_s "$DAEMON_S" --speed 1 --seed "$i" \
    --json "$RAW/daemon_bench_$i.json" >/dev/null 2>"$RAW/daemon_bench_$i.log"
done

step "replay of a 25-minute CSI recording through viwidd, as fast as it takes it"
REPLAY=$RAW/replay
rm -rf "$REPLAY" && mkdir -p "$REPLAY/run" "$REPLAY/state"
VIWID=$BUILD_DIR/clients/tool/viwid
"${RUN[@]}" "$VIWID" simulate --scenario office --duration 1500 --csi --csi-rate 20 \
  --csi-bandwidth 20 --output "$REPLAY/office25.viwidrec" >/dev/null
"$BUILD_DIR/daemon/viwidd" --runtime_dir "$REPLAY/run" --state_dir "$REPLAY/state" \
  >"$REPLAY/viwidd.log" 2>&1 &
DAEMON_PID=$!
trap 'kill "$DAEMON_PID" 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  "$VIWID" status --runtime-dir "$REPLAY/run" --timeout-ms 200 >/dev/null 2>&1 && break
  sleep 0.1
done
t0=$(date +%s.%N)
"$VIWID" replay "$REPLAY/office25.viwidrec" --fast --runtime-dir "$REPLAY/run" >/dev/null
t1=$(date +%s.%N)
"$VIWID" status --runtime-dir "$REPLAY/run" --json >"$REPLAY/status.json"
kill -TERM "$DAEMON_PID" && wait "$DAEMON_PID" || true
trap - EXIT
awk -v a="$t0" -v b="$t1" -v l="$(cut -d' ' -f1 /proc/loadavg)" \
  'BEGIN { printf "{\"data_s\": 1500, \"wall_s\": %.3f, \"load_average_1min\": %s}\n", b - a, l }' \
  >"$RAW/replay.json"

step "soak: ${SOAK[*]} of simulated office with raw CSI through viwidd"
"${RUN[@]}" "$B/soak/viwid_soak" --input csi "${SOAK[@]}" --json "$RAW/soak.json" \
  >"$OUT/soak.txt" 2>"$RAW/soak.log"

step "report"
/usr/bin/python3 "$ROOT/deploy/perf_report.py" --raw "$RAW" --mode "$MODE" --out "$OUT"
echo "wrote $OUT/report.md and $OUT/report.json" >&2
