#!/usr/bin/env bash
# Runs every fuzz target of a build (make fuzz; fuzz/README.md) for SECONDS each, on a scratch copy
# of its seed corpus (the committed corpus never grows). Exits non-zero if any target finds a
# crash, a leak, a timeout or a sanitizer report; the input that found it is kept in
# BUILD/fuzz-findings/<target>/ and the log in BUILD/fuzz-logs/<target>.log.
#   fuzz/run.sh BUILD SECONDS [TARGET...]      (default: every folder of fuzz/corpus)
set -euo pipefail
build=${1:?usage: fuzz/run.sh BUILD SECONDS [TARGET...]}
seconds=${2:?usage: fuzz/run.sh BUILD SECONDS [TARGET...]}
shift 2
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -eq 0 ]; then
  set -- $(cd "$here/corpus" && ls -d */ | tr -d /)
fi

scratch=$(mktemp -d "${TMPDIR:-/tmp}/flyloc-fuzz.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$build/fuzz-logs"
# UBSan is built without recovery: the first report ends the run, with its stack.
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

failed=()
for target in "$@"; do
  bin="$build/fuzz/fuzz_$target"
  log="$build/fuzz-logs/$target.log"
  [ -x "$bin" ] || { echo "fuzz: $bin is missing (build the fuzz_all target)" >&2; exit 1; }
  mkdir -p "$scratch/$target/corpus" "$scratch/$target/findings"
  cp "$here/corpus/$target/"* "$scratch/$target/corpus/"
  if "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$scratch/$target/findings/" \
       "$scratch/$target/corpus" >"$log" 2>&1; then
    status=ok
  else
    status=FAILED
    failed+=("$target")
    mkdir -p "$build/fuzz-findings/$target"
    cp "$scratch/$target/findings/"* "$build/fuzz-findings/$target/" 2>/dev/null || true
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  echo "fuzz_$target: $status, ${runs:-?} executions in ${seconds} s (log: $log)"
  if [ "$status" = FAILED ]; then
    grep -E '^(==[0-9]+==ERROR|SUMMARY|fuzz finding|.*runtime error|.*check failed|terminate called)' "$log" | head -n 5 >&2 || true
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]}; inputs in $build/fuzz-findings/ (reproduce: $build/fuzz/fuzz_TARGET FILE)" >&2
  exit 1
fi
