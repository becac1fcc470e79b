#!/usr/bin/env bash
# Installs every Debian 12 package that viwid's build, tests, tools and Python
# client need, from the system's apt sources only. Non-interactive and
# idempotent: when everything is installed it only asks dpkg and exits.
#
#   ./deploy/install-deps.sh           install what is missing
#   ./deploy/install-deps.sh --check   list what is missing; exit 1 if anything is
#
# Runs as root, or through sudo when it is available.
set -euo pipefail

# The one list of dependencies. Keep a comment per group saying who needs it.
PACKAGES=(
  # Build: every C++ target.
  cmake g++ make pkg-config git
  # ZeroMQ and protobuf: the wire API (proto/), daemon/, clients/lib and the tool.
  libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
  # zlib (recording and map-file CRC-32) and libzip (.npz import in the tool).
  zlib1g-dev libzip-dev
  # libpcap: nexmon_csi captures in the tool (viwid import --nexmon-pcap) and
  # the pcaps its tests write.
  libpcap-dev
  # estimator/: Ceres and Eigen; glog/gflags for logging and command-line flags.
  libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev
  # csi_frontend/: FFTW for the 2D-FFT baseline.
  libfftw3-dev
  # daemon/: sd_notify readiness and watchdog.
  libsystemd-dev
  # test/: GoogleTest and Google Benchmark.
  libgtest-dev libgmock-dev libbenchmark-dev
  # deploy/test-reliability.sh: clang with its sanitizer and libFuzzer
  # runtimes (test/fuzz, VIWID_SANITIZE).
  clang libclang-rt-14-dev
  # clients/python and the plots of the evaluation tools.
  python3 python3-zmq python3-protobuf python3-numpy python3-matplotlib
  # `viwid import --rosbag` (its reader, clients/python/viwid/rosbag_import.py)
  # and test/clients/python/rosbag_import_test.py, which writes bags: ROS 1's
  # rosbag (pulls genpy, which builds message classes from a bag's embedded
  # definitions, so no rf_msgs/nav_msgs package is needed).
  python3-rosbag
  # test/clients/view_browser_test: a real browser (headless) loads
  # `viwid view`'s page.
  chromium
  # test/deploy/: systemd-analyze (verify, security), strace (the sandbox
  # check); cpack -G DEB: dpkg-dev (dpkg-shlibdeps) and file (finds the ELF
  # files); the package's postinst: adduser.
  systemd strace dpkg-dev file adduser
)

missing_packages() {
  local pkg status
  for pkg in "${PACKAGES[@]}"; do
    status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
    if [[ "$status" != "installed" ]]; then
      echo "$pkg"
    fi
  done
}

mapfile -t MISSING < <(missing_packages)

if [[ "${1:-}" == "--check" ]]; then
  if ((${#MISSING[@]} == 0)); then
    echo "install-deps: all ${#PACKAGES[@]} packages are installed"
    exit 0
  fi
  echo "install-deps: missing: ${MISSING[*]}"
  exit 1
fi

if ((${#MISSING[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

SUDO=()
if ((EUID != 0)); then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "install-deps: missing ${MISSING[*]}; run as root or install sudo" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${MISSING[*]}"
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -q --no-install-recommends "${MISSING[@]}"
