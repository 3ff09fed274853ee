#!/usr/bin/env bash
# test_fuzz_loaders: replays every input of tests/fuzz/crashes/ (each a bug the fuzzers
# found, fixed since), then fuzzes the plan loader and the record reader for
# CTCR_FUZZ_SECONDS each (30 by default, about 60 s in all) from the seed corpus: every
# plan of experiments/ and tests/, tests/fuzz/corpus_* (kept inputs), and the records the
# e2e tests left in the build folder if any. Exit 77 (CTest: skipped) only when the
# fuzzers were not built because clang or libFuzzer is missing.
#   run_fuzz.sh <fuzzer folder> <source folder> <work folder>
set -uo pipefail
bin=$1 src=$2 work=$3
secs=${CTCR_FUZZ_SECONDS:-30}
seed=${CTCR_FUZZ_SEED:-1}  # fixed, so that a run is repeatable on one machine

if [ ! -x "$bin/fuzz_plan" ] || [ ! -x "$bin/fuzz_record" ]; then
  if [ -f "$bin/SKIPPED" ]; then
    echo "test_fuzz_loaders: skipped: $(cat "$bin/SKIPPED")"
    exit 77
  fi
  echo "test_fuzz_loaders: no fuzzers in $bin although clang was found at configure time" >&2
  exit 1
fi

rm -rf "$work" && mkdir -p "$work"/{seed_plan,seed_record,new_plan,new_record,artifacts,tmp}
export TMPDIR=$work/tmp  # fuzz_plan's input folder
# libFuzzer leaves crash-/leak-/timeout- files here, with the command to replay them.
common=(-seed="$seed" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1
        -artifact_prefix="$work/artifacts/")

fail=0
# 1. The inputs that once crashed: each must now pass.
for f in "$src"/tests/fuzz/crashes/*; do
  [ -f "$f" ] || continue
  case $(basename "$f") in
    plan-*) target=fuzz_plan ;;
    record-*) target=fuzz_record ;;
    *) echo "test_fuzz_loaders: $f: name it plan-* or record-*" >&2; fail=1; continue ;;
  esac
  if ! "$bin/$target" "${common[@]}" "$f" >"$work/replay.log" 2>&1; then
    echo "test_fuzz_loaders: $f fails again ($target):" >&2
    tail -40 "$work/replay.log" >&2
    fail=1
  fi
done
[ $fail -eq 0 ] && echo "test_fuzz_loaders: $(ls "$src"/tests/fuzz/crashes | wc -l) kept crash inputs pass"

# 2. Seeds. Flat copies (libFuzzer reads folders recursively, and experiments/ holds code).
i=0
while IFS= read -r f; do
  cp "$f" "$work/seed_plan/$(printf '%03d' $i)-$(basename "$f")"; i=$((i + 1))
done < <(find "$src/experiments" "$src/tests" -name '*.yaml' -not -path '*/fuzz/*' | sort)
find "$(dirname "$work")/.." -path '*/trials/*.json' -size -64k 2>/dev/null | head -20 |
  while IFS= read -r f; do cp "$f" "$work/seed_record/"; done
echo "test_fuzz_loaders: seeds: $i plans, $(ls "$work/seed_record" | wc -l) records from the build folder"

# 3. Fuzz. New inputs go to the work folder only; the kept corpus is read, never written.
run() {  # <target> <new corpus> <seed folders...>
  local target=$1 out=$2; shift 2
  echo "test_fuzz_loaders: $target for ${secs} s"
  if ! "$bin/$target" "${common[@]}" -max_total_time="$secs" \
       -dict="$src/tests/fuzz/${target#fuzz_}.dict" "$out" "$@" >"$work/$target.log" 2>&1; then
    echo "test_fuzz_loaders: $target found a bug; its input is in $work/artifacts/" >&2
    grep -E "ERROR|runtime error|SUMMARY|round trip|#[0-9]+ 0x" "$work/$target.log" | head -30 >&2
    echo "fix it, then keep the input as tests/fuzz/crashes/${target#fuzz_}-<what>.<ext>" >&2
    fail=1
  fi
  grep -E "^stat::(number_of_executed_units|average_exec_per_sec)" "$work/$target.log"
}
run fuzz_plan "$work/new_plan" "$work/seed_plan" "$src/tests/fuzz/corpus_plan"
run fuzz_record "$work/new_record" "$work/seed_record" "$src/tests/fuzz/corpus_record"
exit $fail
