#!/usr/bin/env bash
# fuzz/run_fuzz.sh <fuzzer> <target> <build folder> <executions> <seconds> <seed file or folder>...
# One libFuzzer run of a target, until <executions> or <seconds>, whichever comes first (the CMake
# target `fuzz` calls it per target): its working corpus is <build folder>/corpus/<target> (seeded from
# the arguments), crashers go to <build folder>/artifacts/<target>/, the log to <build folder>/
# <target>.log, whose last lines are libFuzzer's final statistics (stat::number_of_executed_units: the
# executions). Exit code: libFuzzer's (0: no crash, hang or
# sanitizer report).
set -euo pipefail
fuzzer=$1 target=$2 out=$3 runs=$4 seconds=$5
shift 5
corpus="$out/corpus/$target" artifacts="$out/artifacts/$target"
mkdir -p "$corpus" "$artifacts"
for seed in "$@"; do
  if [ -d "$seed" ]; then cp -f "$seed"/* "$corpus"/ 2>/dev/null || true; else cp -f "$seed" "$corpus"/; fi
done
# -timeout: an input taking longer than 10 s is a hang; -rss_limit_mb: one using more than 2 GB a leak
"$fuzzer" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$corpus" > "$out/$target.log" 2>&1 || {
  rc=$?
  tail -n 40 "$out/$target.log"
  exit $rc
}
grep -E "^stat::(number_of_executed_units|peak_rss_mb)|^Done" "$out/$target.log" | sed "s/^/$target: /"
