#!/usr/bin/env bash
# The benchmarks behind `make bench`: builds the Google Benchmark programs (every
# add_project_bench target, bench_*) and runs each, one after another, writing
# OUT_DIR/<name>.txt (its console table) and OUT_DIR/<name>.json. Each file appears under
# its name only once its program ended well (a temp name renamed), so a killed or failed
# run leaves the previous results in place.
# Arguments: BUILD_DIR [OUT_DIR] (default out/bench). BENCH_ARGS go to every program,
# e.g. BENCH_ARGS=--benchmark_filter=Step.
set -euo pipefail
build=${1:-build}
out=${2:-out/bench}
read -r -a extra <<<"${BENCH_ARGS:-}"

# The bench targets this build defines (Makefile and Ninja generators both list them).
mapfile -t benches < <(cmake --build "$build" --target help |
                       grep -oE '\bbench_[A-Za-z0-9_]+\b' | sort -u)
[ ${#benches[@]} -gt 0 ] || { echo "run_benchmarks: no bench_* target in $build" >&2; exit 1; }
cmake --build "$build" -j "${JOBS:-$(nproc)}" --target "${benches[@]}"

mkdir -p "$out"
failed=0
for name in "${benches[@]}"; do
  bin=$(find "$build" -type f -name "$name" -perm -u+x -not -path '*/CMakeFiles/*' | head -n 1)
  [ -n "$bin" ] || { echo "run_benchmarks: $name was not built" >&2; failed=1; continue; }
  echo "== $name"
  tmp="$out/.$name.tmp.$$"
  if "$bin" --benchmark_out="$tmp.json" --benchmark_out_format=json "${extra[@]}" |
       tee "$tmp.txt"; then
    [ ! -f "$tmp.json" ] || mv -f "$tmp.json" "$out/$name.json"  # none with --benchmark_list_tests
    mv -f "$tmp.txt" "$out/$name.txt"
  else
    echo "run_benchmarks: $name failed" >&2
    rm -f "$tmp.json" "$tmp.txt"
    failed=1
  fi
done
echo "results: $out"
exit $failed
