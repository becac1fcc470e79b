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
# A unity build: the heavy headers (Ceres, Eigen, protobuf, GoogleTest) are
# parsed once per batch of files, not once per file (from scratch on an idle
# 2-core machine: ~615 -> 304 s; the 376 tests pass the same). A file
# missing an #include can compile here thanks to an earlier file of its
# batch; a plain `cmake -S . -B build` (one file per translation unit, the
# default, deploy/demo.sh's build and the README's package build) still
# catches it.
cmake --fresh -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD=ON \
  -DVIWID_WERROR="${VIWID_WERROR:-OFF}"
cmake --build "$BUILD_DIR" -j"$(nproc)"

status=0
ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 --timeout 600 || status=$?
# The browser test's screenshots of `viwid view` (the CI artifact).
if compgen -G "$BUILD_DIR/test-output/view/*.png" >/dev/null; then
  echo "screenshots of viwid view: $BUILD_DIR/test-output/view/"
fi
exit "$status"
