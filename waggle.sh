#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   bash waggle.sh paper   install dependencies, build, run the paper's experiment
#   bash waggle.sh test    install dependencies, build, run the whole test suite
#   bash waggle.sh deps | build | bench
# Environment: BUILD_DIR (default build), JOBS (default: number of cores),
# WAGGLE_CMAKE_ARGS (extra -D options), SKIP_DEPS=1 to skip apt-get,
# PAPER_OUT (where `paper` writes; default out/paper, replaced on each run).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$here"
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}

# Debian 12 packages the project needs to build, test and plot.
packages=(
  build-essential cmake pkg-config git
  libboost-dev libboost-program-options-dev libboost-math-dev
  libeigen3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpcg-cpp-dev libpcap-dev
  gnuplot-nox parallel
)

deps() {
  [ "${SKIP_DEPS:-0}" = 1 ] && return 0
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "waggle.sh: installing ${missing[*]}" >&2
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

build() {
  # shellcheck disable=SC2086
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release ${WAGGLE_CMAKE_ARGS:-} >/dev/null
  cmake --build "$build_dir" -j "$jobs"
}

cmd=${1:-}
shift || true
case "$cmd" in
  deps) deps ;;
  build) deps; build ;;
  test)
    deps; build
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
    ;;
  paper)
    deps; build
    # A fresh clone holds the committed results/paper; the reproduction goes
    # beside it (PAPER_OUT, default out/paper) so the two can be compared.
    "$build_dir/src/cli/waggle" paper --jobs "$jobs" --out "${PAPER_OUT:-out/paper}" --force "$@"
    ;;
  bench)
    deps; build
    "$build_dir/src/cli/waggle" bench "$@"
    "$build_dir/tests/bench/waggle_microbench"
    ;;
  *)
    echo "usage: bash waggle.sh {paper|test|deps|build|bench} [args...]" >&2
    exit 2
    ;;
esac
