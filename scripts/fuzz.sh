#!/usr/bin/env bash
# Runs Relume's fuzz targets (docs/architecture.md, "Fuzzing") for a bounded time each, in
# parallel, from the sanitizer build (clang, RELUME_FUZZ=ON; scripts/test.sh builds it), and
# prints executions per second and coverage per target. Exit 1 when any target crashed, hung,
# leaked or ran out of memory; the input that did it is named, to be fixed and then kept as a
# regression case in tests/fuzz/regressions/<target>/.
#
#   scripts/fuzz.sh [--seconds N] [--jobs J] [--build DIR] [TARGET...]
#     --seconds N  per target (default 20); --jobs J targets at a time (default: the cores);
#     --build DIR  the sanitizer build (default build-asan); TARGET... default: all of them.
# Each target's corpus grows in DIR/fuzz/corpus/<target>/ (kept between runs, so a long local run
# goes on where the last one stopped), starting from tests/fuzz/corpus/ and regressions/.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=20
parallel=$(nproc)
build=build-asan
targets=()
while (($#)); do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) parallel=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
fuzzer=$build/tests/fuzz/relume_fuzz
if [[ ! -x $fuzzer ]]; then
  echo "fuzz.sh: $fuzzer not built (a clang sanitizer build: cmake -DCMAKE_CXX_COMPILER=clang++" \
       "-DRELUME_SANITIZE=ON, then ninja relume_fuzz)" >&2
  exit 2
fi
if ((${#targets[@]} == 0)); then
  mapfile -t targets < <("$build/tests/fuzz/relume_fuzz_replay" --list)
fi

out=$build/fuzz
mkdir -p "$out"
run_one() {
  local t=$1 seeds=tests/fuzz/corpus/$1 regressions=tests/fuzz/regressions/$1
  local dirs=("$out/corpus/$t" "$seeds")
  [[ -d $regressions ]] && dirs+=("$regressions")
  mkdir -p "$out/corpus/$t" "$out/crashes/$t"
  # -timeout: one input may take 10 s at most (a hang is a failure); -rss_limit_mb: a reader
  # that allocates what a header claims without checking it is a failure too.
  local rc=0
  RELUME_FUZZ_TARGET=$t \
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2560 -print_final_stats=1 \
      -artifact_prefix="$out/crashes/$t/" "${dirs[@]}" > "$out/$t.log" 2>&1 || rc=$?
  echo "$rc" > "$out/$t.status"
}

names=()
for t in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || true; done
  rm -f "$out/$t.status"
  run_one "$t" &
  names+=("$t")
done
wait
failed=0
status=()
for i in "${!names[@]}"; do
  if [[ $(cat "$out/${names[$i]}.status" 2>/dev/null) == 0 ]]; then
    status[$i]=clean
  else
    status[$i]=FAILED
    failed=1
  fi
done

printf '%-14s %10s %9s %7s %7s %7s  %s\n' target runs "exec/s" cov ft corpus result
for i in "${!names[@]}"; do
  t=${names[$i]} log=$out/${names[$i]}.log
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<< "$last")
  printf '%-14s %10s %9s %7s %7s %7s  %s\n' "$t" "${runs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" \
         "${corp:-?}" "${status[$i]}"
done
if ((failed)); then
  for i in "${!names[@]}"; do
    [[ ${status[$i]} == FAILED ]] || continue
    t=${names[$i]}
    echo "== fuzz target $t failed: the end of $out/$t.log =="
    tail -60 "$out/$t.log"
    for f in "$out/crashes/$t"/*; do
      [[ -e $f ]] || continue
      echo "input: $f  (replay: $build/tests/fuzz/relume_fuzz_replay $t $f;" \
           "once fixed, keep it in tests/fuzz/regressions/$t/)"
    done
  done
  exit 1
fi
echo "fuzz: ${#names[@]} targets ran clean for ${seconds} s each (${SECONDS} s in all)"
