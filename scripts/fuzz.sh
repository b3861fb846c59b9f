#!/usr/bin/env bash
# Runs the libFuzzer targets of host/fuzz/ (built by the main build into BUILD/host/fuzz/bin when
# clang++ with libFuzzer is installed). Usage:
#
#   scripts/fuzz.sh [--build DIR] [--out DIR] [--merge] [SECONDS] [TARGET...]
#       every target (or those named) for SECONDS each (default 600), two at a time; a run goes
#       on past a finding (libFuzzer's fork mode) and keeps every crashing input. Per target,
#       OUT/<target>/ (default BUILD/host/fuzz/runs) gets corpus/ (the new inputs; the committed
#       corpus host/fuzz/corpus/<target> is only read), the findings (crash-*, leak-*, oom-*,
#       timeout-*) and log.txt. The table at the end gives executions, coverage (cov: edges, ft:
#       features) and findings per target. --merge folds the new inputs that add coverage into
#       the committed corpus (libFuzzer -merge=1).
#   scripts/fuzz.sh [--build DIR] --smoke TARGET [SECONDS]
#       what ctest -L fuzz runs: one target for SECONDS (default 5) from its committed corpus,
#       a fixed seed, stopping at the first finding (exit 1; the input is kept in
#       BUILD/host/fuzz/smoke/<target>/).
#
# Limits, the same everywhere: 10 s an input (-timeout), 512 MB a single allocation
# (-malloc_limit_mb: the inputs are kilobytes, so a reader allocating what a header says is
# caught), 2 GB resident (-rss_limit_mb). Run it under nice on a shared machine.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
out=""
smoke=0
merge=0
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --smoke) smoke=1; shift ;;
    --merge) merge=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
bin="$build/host/fuzz/bin"
corpora="$here/host/fuzz/corpus"
dicts="$here/host/fuzz/dict"
limits=(-timeout=10 -malloc_limit_mb=512 -rss_limit_mb=2048)

if [ ! -d "$bin" ] || ! ls "$bin"/fuzz_* >/dev/null 2>&1; then
  echo "fuzz.sh: no fuzz targets in $bin: build the project with clang++ and libFuzzer" \
       "installed (scripts/setup.sh, then scripts/build.sh)" >&2
  exit 2
fi

# libFuzzer's options for one target: its dictionary, if it has one.
dict_of() {
  if [ -f "$dicts/$1.dict" ]; then echo "-dict=$dicts/$1.dict"; fi
}

check_target() {
  [ -x "$bin/fuzz_$1" ] || { echo "fuzz.sh: no target '$1' in $bin" >&2; exit 2; }
  [ -d "$corpora/$1" ] || { echo "fuzz.sh: no corpus $corpora/$1" >&2; exit 2; }
}

if [ "$smoke" = 1 ]; then
  [ ${#args[@]} -ge 1 ] || { echo "fuzz.sh: --smoke needs a target" >&2; exit 2; }
  target="${args[0]}"
  seconds="${args[1]:-5}"
  check_target "$target"
  work="$build/host/fuzz/smoke/$target"
  rm -rf "$work"
  mkdir -p "$work/corpus"
  # shellcheck disable=SC2046
  if "$bin/fuzz_$target" -seed=1 -max_total_time="$seconds" -print_final_stats=1 "${limits[@]}" \
       -artifact_prefix="$work/" $(dict_of "$target") "$work/corpus" "$corpora/$target" \
       >"$work/log.txt" 2>&1; then
    grep -E $'^#[0-9]+[ \t]+DONE' "$work/log.txt" | tail -1 || true
    rm -rf "$work"
    exit 0
  fi
  cat "$work/log.txt" >&2
  echo "fuzz.sh: fuzz_$target found a problem; the input is in $work/" >&2
  exit 1
fi

seconds=600
if [ ${#args[@]} -ge 1 ] && [[ "${args[0]}" =~ ^[0-9]+$ ]]; then
  seconds="${args[0]}"
  args=("${args[@]:1}")
fi
targets=("${args[@]}")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$bin"/fuzz_*; do targets+=("$(basename "$f" | sed 's/^fuzz_//')"); done
fi
for t in "${targets[@]}"; do check_target "$t"; done
out="${out:-$build/host/fuzz/runs}"

# One target's run: fork mode (one worker) so that a finding is kept and the run goes on.
run_one() {
  local t="$1" dir="$out/$1"
  mkdir -p "$dir/corpus"
  # shellcheck disable=SC2046
  "$bin/fuzz_$t" -fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1 \
    -max_total_time="$seconds" -use_value_profile=1 "${limits[@]}" -artifact_prefix="$dir/" \
    $(dict_of "$t") "$dir/corpus" "$corpora/$t" >"$dir/log.txt" 2>&1 || true
  if [ "$merge" = 1 ]; then
    "$bin/fuzz_$t" -merge=1 "${limits[@]}" "$corpora/$t" "$dir/corpus" >>"$dir/log.txt" 2>&1
  fi
}

echo "fuzz.sh: ${#targets[@]} targets, $seconds s each, two at a time, into $out" >&2
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n || true; done
  echo "fuzz.sh: fuzz_$t" >&2
  run_one "$t" &
done
wait

# A finding's signature: the report's first line (the exception's what(), the sanitizer's or
# libFuzzer's error) and the innermost frame in carmen's code (not the harness's).
signature() {
  local report what frame
  report="$("$bin/fuzz_$1" -runs=1 "${limits[@]}" "$2" 2>&1 || true)"
  what="$(grep -m1 -E 'what\(\):|runtime error:|fuzz harness:|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)' \
          <<<"$report" | sed -E 's/^ +//; s/^==[0-9]+== ?//' || true)"
  frame="$(grep -E '#[0-9]+ 0x[0-9a-f]+ in .*/(host|golden_model|hls)/' <<<"$report" |
           grep -v '/host/fuzz/' | head -1 | sed -E 's/.* (\/[^ ]+)$/\1/' || true)"
  echo "${what:-no report: fixed since?} @ ${frame:-?}"
}

printf '%-12s %12s %8s %8s %8s %9s\n' target executions cov ft corpus findings
for t in "${targets[@]}"; do
  log="$out/$t/log.txt"
  # Fork mode's status lines: "#<execs>: cov: <edges> ft: <features> corp: <n> ...".
  last="$(grep -E '^#[0-9]+: cov: ' "$log" | tail -1 || true)"
  execs="$(sed -E 's/^#([0-9]+):.*/\1/' <<<"$last")"
  cov="$(sed -E 's/.* cov: ([0-9]+).*/\1/' <<<"$last")"
  ft="$(sed -E 's/.* ft: ([0-9]+).*/\1/' <<<"$last")"
  corp="$(sed -E 's/.* corp: ([0-9]+).*/\1/' <<<"$last")"
  found="$(find "$out/$t" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o \
           -name 'oom-*' -o -name 'timeout-*' \) | wc -l)"
  printf '%-12s %12s %8s %8s %8s %9s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" \
    "$found"
done
echo "findings (count, signature; the inputs are in $out/<target>/):"
for t in "${targets[@]}"; do
  for f in "$out/$t"/crash-* "$out/$t"/leak-* "$out/$t"/oom-* "$out/$t"/timeout-*; do
    if [ -f "$f" ]; then echo "fuzz_$t: $(signature "$t" "$f")"; fi
  done
done | sort | uniq -c
