#!/usr/bin/env bash
# CI fuzz stage: builds the cargo-fuzz (libFuzzer) targets of fuzz/ and
# runs each one for a bounded time from its committed seed corpus (fuzz/corpus/<target>).
# Fails on any crash, failed assertion, leak, timeout (-timeout) or out-of-memory; prints the
# executions of every target. Budget: the whole stage well under 10 minutes on 2 cores.
#
# Environment: FUZZ_SECONDS (per target, default 60), FUZZ_JOBS (targets run at once,
# default 2 = the CI cores), FUZZ_WORK (where corpora grown by the run, logs and crash
# inputs go; default a fresh temporary directory), CARGO_TARGET_DIR (default fuzz/target).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

# cargo-fuzz passes nightly-only flags (-Zsanitizer=address, sanitizer-coverage passes);
# the stable toolchain accepts them with RUSTC_BOOTSTRAP=1, set for this stage only.
export RUSTC_BOOTSTRAP=1
seconds=${FUZZ_SECONDS:-60}
jobs=${FUZZ_JOBS:-2}
work=${FUZZ_WORK:-$(mktemp -d "${TMPDIR:-/tmp}/rps3-fuzz.XXXXXX")}
mkdir -p "$work"
targets=(params_parse trajectory_csv ffi_abi fmu_sequence)
stage_start=$SECONDS

# libFuzzer's runtime is C++ (built by the cc crate inside libfuzzer-sys).
if ! command -v c++ >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq g++
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  t0=$SECONDS
  cargo install cargo-fuzz --locked --version 0.13.2
  echo "fuzz: installed cargo-fuzz in $((SECONDS - t0)) s"
fi

# An absolute target directory, so that the binaries are found whatever cargo resolves from.
target_dir=${CARGO_TARGET_DIR:-$root/fuzz/target}
case $target_dir in /*) ;; *) target_dir="$root/$target_dir" ;; esac
export CARGO_TARGET_DIR=$target_dir

t0=$SECONDS
cargo fuzz build --fuzz-dir fuzz
echo "fuzz: built ${#targets[@]} targets in $((SECONDS - t0)) s"
triple=$(rustc -vV | sed -n 's/^host: //p')
bin_dir="$target_dir/$triple/release"

# The structured targets (arbitrary-driven) decode call sequences from their input: let the
# inputs be long from the start (-len_control=0) instead of growing them slowly.
length_flags() {
  case $1 in
    ffi_abi | fmu_sequence) echo "-max_len=2048 -len_control=0" ;;
    *) echo "-max_len=8192" ;;
  esac
}

run_target() {
  local t=$1 dir="$work/$1"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  # New inputs go to $dir/corpus; the committed seeds are only read.
  "$bin_dir/$t" "$dir/corpus" "$root/fuzz/corpus/$t" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 $(length_flags "$t") \
    -artifact_prefix="$dir/artifacts/" -print_final_stats=1 >"$dir/log" 2>&1
}

pids=()
names=()
for t in "${targets[@]}"; do
  run_target "$t" &
  pids+=($!)
  names+=("$t")
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || echo "${names[0]}" >>"$work/failed"
    pids=("${pids[@]:1}")
    names=("${names[@]:1}")
  fi
done
for i in "${!pids[@]}"; do
  wait "${pids[$i]}" || echo "${names[$i]}" >>"$work/failed"
done

status=0
for t in "${targets[@]}"; do
  log="$work/$t/log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  if grep -qx "$t" "$work/failed" 2>/dev/null; then
    status=1
    echo "fuzz: $t: FAILED after ${execs:-?} executions; log $log; the end of it:"
    grep -v '^#[0-9]' "$log" | tail -60
    for a in "$work/$t/artifacts"/*; do
      [ -f "$a" ] || continue
      echo "fuzz: $t: failing input $a (base64): $(base64 -w0 "$a")"
      echo "fuzz: reproduce: RUSTC_BOOTSTRAP=1 cargo fuzz run --fuzz-dir fuzz $t $a"
    done
  else
    echo "fuzz: $t: ${execs:-?} executions in ${seconds} s (${rate:-?}/s), no failure; corpus $(ls "$work/$t/corpus" | wc -l) inputs"
  fi
done
echo "fuzz: stage took $((SECONDS - stage_start)) s; work directory $work"
exit $status
