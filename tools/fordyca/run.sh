#!/usr/bin/env bash
# Runs one FORDYCA simulation of the paper's experiment and converts its
# output to a row of waggle's runs.csv.
#
# Usage:
#   run.sh --condition rcs|set1..set9|silent|crw --seed N [--ticks N]
#          --template SIERRA/templates/communication.argos --out DIR
#          [--run K (default seed - 1)] [--blocks N] [--threads N] [--nice N]
#          [--schema ace84533|65f9cedf] [--keep]
# Environment: FORDYCA_ENV, a file that sets PATH, LD_LIBRARY_PATH and
# ARGOS_PLUGIN_PATH for the FORDYCA build (the env-COMMIT.sh the build
# writes); or have argos3 and libfordyca.so reachable already.
#
# Writes into DIR:
#   CONDITION-seedN.argos   the experiment file (make_argos.py)
#   CONDITION-seedN/        FORDYCA's output (metrics/*.csv, logs)
#   CONDITION-seedN.log     argos3's standard output and error
#   CONDITION-seedN.row     the runs.csv row (convert.py --row)
#   CONDITION-seedN.cmd     the exact command lines run
# Add the rows up with `convert.py --collect DIR`.
# --ticks defaults to 50000 (the paper's 10,000 s at 5 ticks a second) and
# must be a multiple of 5; metrics are written every 1,000 ticks.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
condition="" seed="" ticks=50000 template="" out="" run="" blocks="" threads=0
nice_level=10 keep=0 schema=ace84533
while [ $# -gt 0 ]; do
  case "$1" in
    --condition) condition=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --ticks) ticks=$2; shift 2 ;;
    --template) template=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --run) run=$2; shift 2 ;;
    --blocks) blocks=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --nice) nice_level=$2; shift 2 ;;
    --schema) schema=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,26p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
die() { echo "run.sh: $*" >&2; exit 1; }
[ -n "$condition" ] && [ -n "$seed" ] && [ -n "$template" ] && [ -n "$out" ] ||
  die "give --condition, --seed, --template and --out (see --help)"
[ -f "$template" ] || die "no template '$template'"
[ -n "$run" ] || run=$(( seed - 1 ))
if [ -n "${FORDYCA_ENV:-}" ]; then
  # shellcheck disable=SC1090
  . "$FORDYCA_ENV"
fi
command -v argos3 >/dev/null || die "argos3 is not on PATH (set FORDYCA_ENV)"

mkdir -p "$out"
out=$(cd "$out" && pwd)
name="$condition-seed$seed"
argos="$out/$name.argos"
rm -rf "${out:?}/$name"
mkdir -p "$out/$name"

gen=(python3 "$here/make_argos.py" --template "$template" --condition "$condition"
     --seed "$seed" --ticks "$ticks" --threads "$threads"
     --output-root "$out" --output-dir "$name" --schema "$schema" --out "$argos")
[ -n "$blocks" ] && gen+=(--blocks "$blocks")
"${gen[@]}"

sim=(nice -n "$nice_level" argos3 -c "$argos")
conv=(python3 "$here/convert.py" --row --condition "$condition" --run "$run" --seed "$seed"
      "$out/$name")
{
  printf '%q ' "${gen[@]}"; echo
  printf '%q ' "${sim[@]}"; echo
  printf '%q ' "${conv[@]}"; echo
} > "$out/$name.cmd"

start=$(date +%s)
if ! "${sim[@]}" > "$out/$name.log" 2>&1; then
  tail -20 "$out/$name.log" >&2
  die "argos3 failed (see $out/$name.log)"
fi
end=$(date +%s)
echo "# wall time $(( end - start )) s for $ticks ticks" >> "$out/$name.cmd"
"${conv[@]}" > "$out/$name.row"
cat "$out/$name.row"
if [ "$keep" != 1 ]; then
  # FORDYCA's logs are large; the metrics are what convert.py reads.
  find "$out/$name" -maxdepth 1 -name '*.log' -size +10M -delete
fi
