#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   bash waggle.sh paper   install dependencies, build, run the paper's experiment
#   bash waggle.sh test    install dependencies, build, run the whole test suite
#   bash waggle.sh deps | build | bench
#   bash waggle.sh speed  time whole runs and the event kernel into results/bench
#                         (SPEED_RUNS runs a case, default 3; extra arguments go
#                         to `waggle bench --record`), then count instructions per
#                         robot-tick under valgrind (SPEED_AGAINST=PATH: another
#                         waggle executable counted beside this one)
#   bash waggle.sh fuzz [SECONDS]   build the libFuzzer targets (clang, in build-fuzz)
#                                   and run each SECONDS (default 60) from its corpus
# Environment: BUILD_DIR (default build), JOBS (default: number of cores),
# WAGGLE_CMAKE_ARGS (extra -D options), SKIP_DEPS=1 to skip apt-get,
# PAPER_OUT (where `paper` writes; default out/paper: a finished run there is
# replaced, an interrupted one resumed).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$here"
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}

# Debian 12 packages the project needs to build, test and plot.
packages=(
  build-essential cmake pkg-config git
  libboost-dev libboost-program-options-dev libboost-math-dev
  libeigen3-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpcg-cpp-dev libpcap-dev zlib1g-dev libchipmunk-dev
  gnuplot-nox parallel
)

# Only the tests need these: the viewer's browser test drives Debian's
# Chromium from Node (puppeteer-core from npm, tests/view/package-lock.json).
# Debian's nodejs comes without npm (the npm package adds it); a Node.js
# from elsewhere (NodeSource) ships its own npm and conflicts with Debian's.
# The emulator's tests drive external nodes written in Python. The Wireshark
# dissector's test (tools/wireshark) runs tshark.
test_packages=(chromium nodejs python3 tshark)

# Only `waggle.sh speed` needs this: callgrind counts instructions.
speed_packages=(valgrind)

# Only `waggle.sh fuzz` needs these: clang and its libFuzzer runtime.
fuzz_packages=(clang libclang-rt-14-dev)

# deps [package...]: installs what is missing of the packages (default: packages).
deps() {
  [ "${SKIP_DEPS:-0}" = 1 ] && return 0
  local want=("$@")
  [ ${#want[@]} -eq 0 ] && want=("${packages[@]}")
  local missing=()
  for p in "${want[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "waggle.sh: installing ${missing[*]}" >&2
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  # tshark's wireshark-common asks whether users other than root may capture
  # packets; the answer is given beforehand (no: the tests only read capture
  # files), so the install never stops at the question.
  if printf '%s\n' "${missing[@]}" | grep -qx tshark; then
    echo "wireshark-common wireshark-common/install-setuid boolean false" | "${sudo[@]}" debconf-set-selections
  fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

build() {
  # shellcheck disable=SC2086
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release ${WAGGLE_CMAKE_ARGS:-} >/dev/null
  cmake --build "$build_dir" -j "$jobs"
}

# The libFuzzer targets of tests/fuzz and their corpora, one name each:
# tests/fuzz/corpus/NAME, tests/fuzz/NAME.dict (if any), build-fuzz/tests/fuzz/fuzz_NAME.
fuzz_targets=(packet channel scenario sweep record bridge bookkeeping)

fuzz() {
  local seconds=${1:-60}
  local dir=build-fuzz
  # Libraries get -fsanitize=fuzzer-no-link,address,undefined (WAGGLE_FUZZ);
  # tests and benchmarks are not needed.
  CC=clang CXX=clang++ cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWAGGLE_FUZZ=ON \
    -DWAGGLE_BUILD_TESTS=OFF -DWAGGLE_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$dir" -j "$jobs" --target waggle_fuzzers
  # Runs grow a scratch copy of each corpus, never the committed one; crash
  # reproducers land in the scratch folder's artifacts/ and are reported.
  local scratch
  scratch=$(mktemp -d)
  local failed=()
  for t in "${fuzz_targets[@]}"; do
    mkdir -p "$scratch/$t/corpus" "$scratch/$t/artifacts"
    cp tests/fuzz/corpus/"$t"/* "$scratch/$t/corpus/"
    local dict=()
    [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
    echo "== fuzz $t (${seconds}s) =="
    # A fixed seed (FUZZ_SEED, default 1) makes a run's inputs reproducible.
    if ! "$dir/tests/fuzz/fuzz_$t" "${dict[@]}" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=2048 \
        -max_len=4096 -print_final_stats=1 -artifact_prefix="$scratch/$t/artifacts/" \
        "$scratch/$t/corpus" > "$scratch/$t/log" 2>&1 || [ -n "$(ls -A "$scratch/$t/artifacts")" ]; then
      failed+=("$t")
      tail -n 60 "$scratch/$t/log" >&2
      ls "$scratch/$t/artifacts" >&2
    fi
    grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::average_exec_per_sec)' "$scratch/$t/log" || true
  done
  if [ ${#failed[@]} -gt 0 ]; then
    echo "fuzz: findings in ${failed[*]}; reproducers kept in $scratch" >&2
    return 1
  fi
  rm -rf "$scratch"
  echo "fuzz: ${#fuzz_targets[@]} targets, no findings"
}

cmd=${1:-}
shift || true
case "$cmd" in
  deps) deps ;;
  build) deps; build ;;
  test)
    deps "${packages[@]}" "${test_packages[@]}"
    command -v npm >/dev/null 2>&1 || deps npm
    build
    # The browser test's one npm package, pinned by its lock file; no browser
    # download. Without npm (SKIP_DEPS=1 on a machine without it) the browser
    # test reports itself skipped.
    if command -v npm >/dev/null 2>&1; then
      (cd tests/view && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
    else
      echo "waggle.sh: no npm; the browser test (View.*) will be skipped" >&2
    fi
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
    ;;
  paper)
    deps; build
    # A fresh clone holds the committed results/paper/text; the reproduction
    # goes beside it (PAPER_OUT, default out/paper) so the two can be compared.
    # A finished earlier reproduction there is replaced; an interrupted one is
    # resumed (its finished runs are kept).
    paper_out="${PAPER_OUT:-out/paper}"
    force=()
    [[ -f "$paper_out/runs.csv" ]] && force=(--force)
    "$build_dir/src/cli/waggle" paper --jobs "$jobs" --out "$paper_out" "${force[@]}" "$@"
    ;;
  fuzz)
    deps "${packages[@]}" "${fuzz_packages[@]}"
    fuzz "$@"
    ;;
  bench)
    deps; build
    "$build_dir/src/cli/waggle" bench "$@"
    "$build_dir/tests/bench/waggle_microbench"
    ;;
  speed)
    # The README's speed table: whole runs (waggle bench --record, about 10
    # minutes) and the event kernel against its baselines (Google Benchmark),
    # into results/bench, then the table's numbers refreshed from them.
    deps "${packages[@]}" "${speed_packages[@]}"
    build
    mkdir -p results/bench
    "$build_dir/src/cli/waggle" bench --record results/bench --runs "${SPEED_RUNS:-3}" "$@"
    "$build_dir/tests/bench/waggle_microbench" --benchmark_filter='BM_Hold' --benchmark_repetitions=3 \
      --benchmark_report_aggregates_only=true --benchmark_format=csv > results/bench/kernel.csv.partial
    mv results/bench/kernel.csv.partial results/bench/kernel.csv
    against=()
    [ -n "${SPEED_AGAINST:-}" ] && against=(--against "$SPEED_AGAINST")
    "$build_dir/src/cli/waggle" bench --instructions "${against[@]}" --record results/bench
    "$build_dir/src/cli/waggle" prose README.md
    ;;
  *)
    echo "usage: bash waggle.sh {paper|test|deps|build|bench|speed|fuzz} [args...]" >&2
    exit 2
    ;;
esac
