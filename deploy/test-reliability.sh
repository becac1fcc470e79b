#!/usr/bin/env bash
# The reliability suites (docs/DEVELOPING.md "Reliability builds"), run by
# .ci/run after the normal tests:
#   build-asan  clang, AddressSanitizer + UndefinedBehaviorSanitizer (UB aborts),
#               -O1, with the libFuzzer targets: the WHOLE test suite, then
#               every fuzz target for VIWID_FUZZ_SECONDS each
#   build-tsan  clang, ThreadSanitizer: viwidd and the daemon's tests (label daemon)
# Each build directory is configured fresh (object files of an earlier run are
# reused when still valid). Prints a summary with the time of each step; the
# exit status is 0 only when every step passed.
#
#   VIWID_FUZZ_SECONDS  seconds per fuzz target (default 20)
#   VIWID_WERROR        ON turns compiler warnings into errors (.ci/run sets it)
#   RELIABILITY_ONLY    asan, fuzz or tsan: run only that part (asan builds
#                       the fuzzers too; fuzz needs the asan build)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

./deploy/install-deps.sh || exit 1

FUZZ_SECONDS=${VIWID_FUZZ_SECONDS:-20}
ONLY=${RELIABILITY_ONLY:-}
JOBS=$(nproc)
# -O1: the sanitizers' usual optimization level (readable reports, about half
# the compile time of -O3); NDEBUG as in the Release build the tests expect.
OPT="-O1 -gline-tables-only -DNDEBUG"
# Unity builds: the heavy headers (Ceres, Eigen, protobuf, GoogleTest) are
# parsed once per batch of files instead of once per file (fresh clone, idle
# 2-core machine: ASan build 601 -> 449 s, TSan build 198 -> 143 s), as is
# the normal build of deploy/test.sh; a plain configure (one file per
# translation unit) still catches a missing #include.
COMMON=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
        "-DCMAKE_CXX_FLAGS_RELEASE=$OPT" "-DCMAKE_C_FLAGS_RELEASE=$OPT" -DCMAKE_UNITY_BUILD=ON
        -DVIWID_BUILD_BENCHMARKS=OFF -DVIWID_WERROR="${VIWID_WERROR:-OFF}")

export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:handle_abort=1
export UBSAN_OPTIONS=print_stacktrace=1
export TSAN_OPTIONS="suppressions=$PWD/test/sanitizers/tsan.supp:second_deadlock_stack=1"

SUMMARY=()
FAILED=0
# step NAME COMMAND...: runs and times one step, records its outcome.
step() {
  local name=$1 start status
  shift
  echo "=== $name: $*"
  start=$(date +%s)
  "$@"
  status=$?
  local secs=$(($(date +%s) - start))
  if ((status == 0)); then
    SUMMARY+=("$(printf '%-28s ok      %4d s' "$name" "$secs")")
  else
    SUMMARY+=("$(printf '%-28s FAILED  %4d s (status %d)' "$name" "$secs" "$status")")
    FAILED=1
  fi
  return "$status"
}

if [[ -z "$ONLY" || "$ONLY" == asan || "$ONLY" == fuzz ]]; then
  if step "asan+ubsan configure" cmake --fresh -S . -B build-asan "${COMMON[@]}" \
       -DVIWID_SANITIZE=address,undefined -DVIWID_FUZZ=ON \
       -DVIWID_FUZZ_SECONDS="$FUZZ_SECONDS" >/dev/null &&
     step "asan+ubsan build" cmake --build build-asan -j"$JOBS"; then
    if [[ "$ONLY" != fuzz ]]; then
      # Not run here, each for a reason that is not memory safety (all run in
      # the normal suite; docs/DEVELOPING.md, "Reliability builds"):
      # - the deploy tests (unit, strace sandbox, .deb): not even built with a
      #   sanitizer (test/CMakeLists.txt); LeakSanitizer cannot run under
      #   strace (ptrace).
      # - clients.install_find_package: links an uninstrumented consumer
      #   against the instrumented static libraries.
      # - DaemonLoad.Flood...: bounds peak RSS at 256 MB; ASan's shadow memory
      #   and quarantine put it at ~340 MB.
      # - two accuracy bars on simulated data whose margin depends on the
      #   compiler's floating-point code (clang -O1 here, gcc -O3 there): they
      #   miss by margin with no sanitizer report (calibration 1.14 deg vs 1;
      #   fixed-lag median 0.154 m vs odometry's 0.143 m on that short run).
      # - Nonlinear.LinearArray...OverFourRuns: eight 600-s SLAM runs (~17 s
      #   in the normal suite, several minutes under ASan), and an accuracy
      #   ratio like the two above; its code paths run in the other Nonlinear
      #   tests, which stay.
      # - PoseCovarianceSim.*: two full simulated runs that measure the
      #   covariance's consistency (~3 s each normally, ~75 s under ASan); the
      #   same code runs here in PoseCovariance.*, PublishedCovariance.* and
      #   BlockCovariance.*.
      # - Recovery.*: four long simulated runs (~20 s in the normal suite) and
      #   an accuracy bar like the ones above; the code they run is the
      #   estimator's ordinary path, which the other tests cover here.
      ASAN_SKIP='clients\.install_find_package|DaemonLoad\.FloodIsCounted'
      ASAN_SKIP+='|CalibrationEstimate\.RecoversInjectedOffsetsWithin1Degree'
      ASAN_SKIP+='|Nonlinear\.FixedLagStaysWithinTenPercentOfBatchAndApsConverge'
      ASAN_SKIP+='|Nonlinear\.LinearArrayWithMirroredBearingsStaysNearTheSquareArrayOverFourRuns'
      ASAN_SKIP+='|PoseCovarianceSim\.|Recovery\.'
      VIWID_TEST_TIMEOUT_SCALE=2 step "asan+ubsan tests" ctest --test-dir build-asan --output-on-failure -j2 \
        --timeout 900 -LE fuzz -E "$ASAN_SKIP"
    fi
    # Two at a time: each fuzzer is one process on one core.
    step "fuzz (${FUZZ_SECONDS} s/target)" ctest --test-dir build-asan --output-on-failure \
      -j2 -L fuzz
  fi
fi

if [[ -z "$ONLY" || "$ONLY" == tsan ]]; then
  step "tsan configure" cmake --fresh -S . -B build-tsan "${COMMON[@]}" \
    -DVIWID_SANITIZE=thread >/dev/null &&
    step "tsan build (daemon)" cmake --build build-tsan -j"$JOBS" --target viwid_daemon_tests &&
    # The daemon tests' shutdown budgets (2 s) are for the normal build; TSan
    # runs the daemon several times slower.
    VIWID_TEST_TIMEOUT_SCALE=4 step "tsan daemon tests" ctest --test-dir build-tsan --output-on-failure -j2 \
      --timeout 900 -L daemon
fi

echo
echo "=== reliability summary"
printf '%s\n' "${SUMMARY[@]}"
exit "$FAILED"
