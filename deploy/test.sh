#!/usr/bin/env bash
# The test command of the README: installs missing dependencies, configures a
# fresh build directory, builds everything, runs ctest and ends with ctest's
# summary. The exit status is ctest's (or the first failing step's).
#
#   BUILD_DIR      build directory (default: build-tests in the repository)
#   VIWID_WERROR   ON turns compiler warnings into errors (.ci/run sets it)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

./deploy/install-deps.sh

BUILD_DIR=${BUILD_DIR:-build-tests}
# --fresh discards the cache so the configuration is exactly this one; object
# files of an earlier run are reused where they are still valid.
cmake --fresh -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release \
  -DVIWID_WERROR="${VIWID_WERROR:-OFF}"
cmake --build "$BUILD_DIR" -j"$(nproc)"

status=0
ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 --timeout 600 || status=$?
exit "$status"
