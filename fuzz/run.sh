#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (ASan + UBSan, separate build dir build/fuzz) and
# runs each for a bounded time. Usage:
#   fuzz/run.sh [READER...]          readers: raw_sidecar nrrd metaimage nifti nifti_gz dicom inv3
#                                    protocol (the viewer's messages, file-picker paths, Host/Origin)
# Environment: FUZZ_SECONDS (per harness, default 30), FUZZ_BUILD (default build/fuzz),
#   CXX (default clang++), FUZZ_SEEDS=1 to regenerate fuzz/corpus/ first, FUZZ_ARGS (extra
#   libFuzzer flags), FUZZ_MALLOC_LIMIT_MB (one allocation above it is an OOM finding, default
#   512), FUZZ_KEEP_GOING=1 to fuzz on past crashes (libFuzzer -fork=1 with
#   -ignore_crashes/-ignore_ooms/-ignore_timeouts; the CI default stops at the first one).
# Exit status 1 if a harness crashed; its input is in $FUZZ_BUILD/artifacts/<reader>/ (copy it
# to fuzz/regressions/<reader>/ to keep it).
# Inputs in fuzz/regressions/<reader>/ are replayed before fuzzing. The committed seeds in
# fuzz/corpus/<reader>/ are read only; new inputs go to $FUZZ_BUILD/corpus/<reader>/.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FUZZ_BUILD:-$root/build/fuzz}
seconds=${FUZZ_SECONDS:-30}
all_readers=(raw_sidecar nrrd metaimage nifti nifti_gz dicom inv3 protocol)
readers=("$@")
[[ ${#readers[@]} -eq 0 ]] && readers=("${all_readers[@]}")

if [[ ! -f $build/build.ninja ]]; then
  # RelWithDebInfo without -DNDEBUG: optimised, symbolised stacks, assertions on.
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="${CXX:-clang++}" -DDASRAY_FUZZ=ON \
    -DDASRAY_BUILD_TESTS=OFF -DDASRAY_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" >/dev/null
fi
targets=()
for r in "${readers[@]}"; do targets+=("fuzz_$r"); done
[[ ${FUZZ_SEEDS:-0} == 1 ]] && targets+=(fuzz_make_seeds)
ninja -C "$build" "${targets[@]}"
if [[ ${FUZZ_SEEDS:-0} == 1 ]]; then
  "$build/fuzz/fuzz_make_seeds" "$root/fuzz/corpus"
fi

# The harnesses' temporary files (crashed runs leave theirs): RAM-backed where possible.
scratch_base=/dev/shm
[[ -d $scratch_base && -w $scratch_base ]] || scratch_base=${TMPDIR:-/tmp}
DASRAY_FUZZ_TMP=$(mktemp -d "$scratch_base/dasray-fuzz-run.XXXXXX")
export DASRAY_FUZZ_TMP
trap 'rm -rf "$DASRAY_FUZZ_TMP"' EXIT

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
summary=()
for r in "${readers[@]}"; do
  exe=$build/fuzz/fuzz_$r
  log=$build/logs/$r.log
  work=$build/corpus/$r
  artifacts=$build/artifacts/$r/
  mkdir -p "$work" "$artifacts" "$build/logs"
  dict=()
  [[ -f $root/fuzz/dict/$r.dict ]] && dict=(-dict="$root/fuzz/dict/$r.dict")

  # Replay the saved crashers first: each must now run clean.
  shopt -s nullglob
  regressions=("$root"/fuzz/regressions/"$r"/*)
  shopt -u nullglob
  if [[ ${#regressions[@]} -gt 0 ]]; then
    if ! "$exe" -runs=1 -artifact_prefix="$artifacts" -rss_limit_mb=2560 -malloc_limit_mb="${FUZZ_MALLOC_LIMIT_MB:-512}" "${regressions[@]}" >"$build/logs/$r.regressions.log" 2>&1 </dev/null; then
      echo "fuzz_$r: a regression input crashes again (see $build/logs/$r.regressions.log)"
      status=1
    fi
  fi

  echo "fuzz_$r: ${seconds} s ..."
  mode=()
  [[ ${FUZZ_KEEP_GOING:-0} == 1 ]] && mode=(-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)
  rc=0
  # shellcheck disable=SC2086
  "$exe" "${mode[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2560 -malloc_limit_mb="${FUZZ_MALLOC_LIMIT_MB:-512}" -print_final_stats=1 \
    -artifact_prefix="$artifacts" "${dict[@]}" ${FUZZ_ARGS:-} "$work" "$root/fuzz/corpus/$r" \
    >"$log" 2>&1 </dev/null || rc=$?
  # (|| true: a log without the line must not end the script under set -e.)
  if [[ ${FUZZ_KEEP_GOING:-0} == 1 ]]; then
    # Fork mode: progress lines "#EXECS: cov: N ft: ... exec/s S oom/timeout/crash: a/b/c ...".
    last=$(grep -E '^#[0-9]+: cov:' "$log" | tail -1 || true)
    execs=$(sed -E 's/^#([0-9]+):.*/\1/' <<<"$last")
    speed=$(grep -oE 'exec/s [0-9]+' <<<"$last" | grep -oE '[0-9]+$' || true)
    cov=$(grep -oE 'cov: [0-9]+' <<<"$last" | grep -oE '[0-9]+$' || true)
    found=$(grep -oE 'oom/timeout/crash: [0-9/]+' <<<"$last" | grep -oE '[0-9/]+$' || true)
    result=ok
    if [[ -z $last ]]; then
      result="FAILED (rc $rc, no progress line; see $log)"
      status=1
    elif [[ $found != 0/0/0 ]]; then
      result="FOUND oom/timeout/crash $found, inputs in $artifacts"
      status=1
    fi
  else
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
    speed=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
    result=ok
    if [[ $rc -ne 0 ]]; then
      what=$(grep -m1 -o '==[0-9]*==ERROR.*\|ERROR: libFuzzer.*\|runtime error: .*\|terminate called.*' "$log" || true)
      result="CRASH (rc $rc): ${what:-see $log}"
      status=1
    fi
  fi
  summary+=("$(printf '%-12s execs %-10s exec/s %-7s cov %-6s %s' "$r" "${execs:-?}" "${speed:-?}" "${cov:-?}" "$result")")
done

echo
echo "libFuzzer, ${seconds} s per harness (logs in $build/logs/):"
printf '  %s\n' "${summary[@]}"
exit $status
