#!/usr/bin/env bash
# Runs the libFuzzer targets of a VISUALLOC_FUZZ=ON build, one after another.
#   run_fuzzers.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]
# TARGETs: map_yaml rig_yaml scenario_yaml csv detector (default: all).
# Each run starts from: its corpus BUILD_DIR/fuzz_work/corpus/<target>/ (kept
# between runs, grows), seeds made afresh from real files (the shared data of
# VISUALLOC_SHARED_DATA in BUILD_DIR's CMake cache, the built-in scenarios, a
# 1 s simulated dataset with images) and the committed crash cases
# test/fuzz_regressions/<target>/. Nothing is copied into the repository.
# A crash, sanitizer report, leak, timeout (10 s an input) or out-of-memory
# input is saved as BUILD_DIR/fuzz_work/artifacts/<target>/<kind>-<sha1>; the
# script then prints how to replay it and exits 1 after running the others.
# Prints "fuzz <target>: passed|FAILED ..." a target. FUZZ_ARGS adds libFuzzer
# options (e.g. FUZZ_ARGS=-jobs=2 for a long run on a free machine).
set -uo pipefail
[ $# -ge 2 ] || { sed -n '2,16p' "$0"; exit 2; }
build=$(cd "$1" && pwd); seconds=$2; shift 2
targets=("$@"); [ ${#targets[@]} -gt 0 ] || targets=(map_yaml rig_yaml scenario_yaml csv detector)
repo=$(cd "$(dirname "$0")/../.." && pwd)
work="$build/fuzz_work"
shared=$(sed -n 's/^VISUALLOC_SHARED_DATA:PATH=//p' "$build/CMakeCache.txt")
[ -d "$shared" ] || { echo "fuzz: no shared data at '$shared' (seeds from the scenarios and the simulator only)"; shared=""; }

# --- seeds, from real files, made afresh ---------------------------------
seeds="$work/seeds"
rm -rf "$seeds"
for t in map_yaml rig_yaml scenario_yaml csv detector; do mkdir -p "$seeds/$t"; done
# csv_seed KIND_CHAR FILE NAME: the first rows of FILE behind the kind byte (fuzz_entries.h).
csv_seed() { { printf '%s' "$1"; head -n 30 "$2"; } >"$seeds/csv/$3"; }
if [ -n "$shared" ]; then
  for d in "$shared"/*/; do
    n=$(basename "$d")
    [ -f "$d/map.yaml" ] && cp "$d/map.yaml" "$seeds/map_yaml/$n"
    for r in rig expected_rig; do [ -f "$d/$r.yaml" ] && cp "$d/$r.yaml" "$seeds/rig_yaml/${n}_$r"; done
    [ -f "$d/sightings.csv" ] && csv_seed 0 "$d/sightings.csv" "${n}_sightings"
    [ -f "$d/groundtruth.csv" ] && csv_seed 1 "$d/groundtruth.csv" "${n}_groundtruth"
    for img in "$d"/*.jpg; do
      [ -f "$img" ] && [ -f "${img%.jpg}.txt" ] || continue
      "$build/fuzz/fuzz_detector_seeds" "$img" "${img%.jpg}.txt" "$seeds/detector" || {
        echo "fuzz detector: FAILED, fuzz_detector_seeds could not make seeds from $img"; exit 1; }
    done
  done
fi
cp "$repo"/libvisualloc/scenarios/*.yaml "$seeds/scenario_yaml/"
sim="$work/sim"
rm -rf "$sim"
if "$build/tools/visualloc" simulate --scenario warehouse_loop --duration 1 --images --out "$sim" >"$work/sim.log" 2>&1; then
  cp "$sim/map.yaml" "$seeds/map_yaml/simulated"
  cp "$sim/rig.yaml" "$seeds/rig_yaml/simulated"
  for f in odometry groundtruth initial_pose; do [ -f "$sim/$f.csv" ] && csv_seed 1 "$sim/$f.csv" "sim_$f"; done
  csv_seed 0 "$sim/sightings.csv" sim_sightings
  csv_seed 2 "$sim/frames.csv" sim_frames
else
  echo "fuzz: the simulator failed ($work/sim.log); fewer seeds"
fi

# --- runs -----------------------------------------------------------------
status=0
for t in "${targets[@]}"; do
  exe="$build/fuzz/fuzz_$t"
  [ -x "$exe" ] || { echo "fuzz $t: FAILED, no fuzzer $exe (build with -DVISUALLOC_FUZZ=ON)"; status=1; continue; }
  mkdir -p "$work/corpus/$t" "$work/artifacts/$t"
  dirs=("$work/corpus/$t" "$seeds/$t")
  [ -d "$repo/test/fuzz_regressions/$t" ] && dirs+=("$repo/test/fuzz_regressions/$t")
  max_len=16384; [ "$t" = detector ] && max_len=65536
  log="$work/$t.log"
  # shellcheck disable=SC2086
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=$max_len \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/$t/" ${FUZZ_ARGS:-} "${dirs[@]}" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  corpus=$(find "$work/corpus/$t" -type f | wc -l)
  if [ $rc -eq 0 ]; then
    echo "fuzz $t: passed, ${execs:-?} inputs in ${seconds} s, corpus $corpus"
  else
    status=1
    echo "fuzz $t: FAILED (exit $rc), log $log:"
    grep -E "ERROR|SUMMARY|runtime error|fuzz oracle|Test unit written" "$log" | head -8 | sed 's/^/  /'
    echo "  replay: $exe ARTIFACT; then fix the bug and commit the input as test/fuzz_regressions/$t/<name>"
  fi
done
exit $status
