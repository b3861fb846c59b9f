#!/usr/bin/env bash
# Configures, builds and runs the default test suite (scripts/ctest_default.sh) with
# AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer on everything compiled
# (-DCARMEN_SANITIZE=ON: the libraries, carmen, the tests, the Verilated models and the models
# carmen builds at run time), in a tree of its own: build-sanitize/ (or $1). Fails if any test
# fails or any process, a carmen run by a test included, wrote a sanitizer report.
# Also the ctest test `sanitize` (label sanitize); see docs/reliability.md.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(realpath -m "${1:-$here/build-sanitize}")"
# A report fails its process with exit 86, which no test expects of a carmen (they check exit
# codes exactly); ASan's and LSan's reports are also kept in sanitizer-reports/asan.<pid>, so that
# one in a process whose output a test swallows is still seen (UBSan writes to stderr only).
reports="$build/sanitizer-reports"
rm -rf "$reports"
mkdir -p "$reports"
export ASAN_OPTIONS="halt_on_error=1:exitcode=86:log_path=$reports/asan:detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:exitcode=86:print_stacktrace=1"
status=0
"$here/scripts/build.sh" "$build" -DCARMEN_SANITIZE=ON || status=$?
if [[ $status -eq 0 ]]; then
  "$here/scripts/ctest_default.sh" "$build" || status=$?
fi
if compgen -G "$reports/*" >/dev/null; then
  for r in "$reports"/*; do
    echo "==== sanitizer report $r"
    cat "$r"
  done
  echo "test_sanitize: $(ls "$reports" | wc -l) sanitizer report(s) in $reports" >&2
  exit 1
fi
exit "$status"
