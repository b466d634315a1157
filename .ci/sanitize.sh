#!/usr/bin/env bash
# CI sanitizer stage: the C harness of tests/c under AddressSanitizer +
# UndefinedBehaviorSanitizer, then under valgrind memcheck, and the FMU's C ABI tests
# (fmu/tests/abi.rs, which load the C FMU runtime like an importer) against the runtime
# built with AddressSanitizer + UndefinedBehaviorSanitizer, and under valgrind.
#
# - ASan/UBSan instrument the C side (harness, golden-file reader, the generated C kernel)
#   and intercept every malloc/free, the Rust library's included, so heap overflows on
#   either side of the ABI and leaks are reported; the Rust code itself is not instrumented
#   (the fuzz targets of .ci/fuzz.sh are: they run the Rust crates under ASan).
# - valgrind memcheck sees every instruction, of the uninstrumented release librps3.so and
#   C FMU runtime too: invalid reads and writes, uninitialised values, definite leaks.
# Any report fails the stage. Budget: a few minutes on 2 cores after the release build.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
stage_start=$SECONDS

need=()
command -v cc >/dev/null || need+=(gcc)
command -v valgrind >/dev/null || need+=(valgrind)
if [ ${#need[@]} -gt 0 ]; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"
fi

target_dir=${CARGO_TARGET_DIR:-$root/target}
case $target_dir in /*) ;; *) target_dir="$root/$target_dir" ;; esac
export CARGO_TARGET_DIR=$target_dir
release="$target_dir/release"
work="$target_dir/sanitize"
rm -rf "$work"
mkdir -p "$work/scratch"

cargo build --release -p rps3-ffi
# librps3.so's SONAME is librps3.so.0 (ffi/build.rs): the name the harness loads at run time.
ln -sf librps3.so "$release/librps3.so.0"
native_libs="-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc"  # rps3::NATIVE_STATIC_LIBS (Linux)
strict=(-std=c99 -pedantic -Wall -Wextra -Werror)
san=(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1:exitcode=86:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:exitcode=87
valgrind=(valgrind --quiet --error-exitcode=88 --leak-check=full --errors-for-leak-kinds=definite
  --show-leak-kinds=definite --track-origins=yes)

status=0
step() {
  local name=$1
  shift
  local t0=$SECONDS
  if "$@" >"$work/$name.log" 2>&1; then
    echo "sanitize: $name: clean ($((SECONDS - t0)) s): $(grep -E 'checks|passed|test result' "$work/$name.log" | tail -1)"
  else
    status=1
    echo "sanitize: $name: FAILED (exit $?), $((SECONDS - t0)) s; the end of $work/$name.log:"
    tail -60 "$work/$name.log"
  fi
}

# 1. The C harness and the generated C kernel under ASan + UBSan (static librps3.a).
cc "${strict[@]}" "${san[@]}" -Iffi/include -Itests/c tests/c/harness.c tests/c/golden.c \
  "$release/librps3.a" $native_libs -pthread -o "$work/harness-asan"
step harness-asan "$work/harness-asan" "$root" "$work/scratch"
cc "${strict[@]}" "${san[@]}" -Igenerated/c -Itests/c tests/c/kernel_harness.c tests/c/golden.c \
  generated/c/rps3_kernels.c -lm -o "$work/kernel-harness-asan"
step kernel-harness-asan "$work/kernel-harness-asan" "$root"

# 2. The C harness under valgrind memcheck, against the shared librps3.so.
cc "${strict[@]}" -O2 -g -Iffi/include -Itests/c tests/c/harness.c tests/c/golden.c \
  -L"$release" -lrps3 -Wl,-rpath,"$release" -pthread -lm -o "$work/harness-shared"
step harness-valgrind "${valgrind[@]}" "$work/harness-shared" "$root" "$work/scratch"

# 3. The FMU's C ABI tests (call sequences, NULLs, FMU states, two instances in two
#    threads, logging, motion files, derivatives) against the C FMU runtime: built with
#    ASan + UBSan (the runtimes preloaded into the uninstrumented test executable), then the
#    library the tests use by default (fmu/build.rs, the shipped flags) under valgrind.
abi_exe=$(cargo test --release -p rps3-fmu --test abi --no-run 2>&1 \
  | sed -n 's/^ *Executable tests\/abi\.rs (\(.*\))$/\1/p' | tail -1)
[ -n "$abi_exe" ] || { echo "sanitize: cannot find the rps3-fmu abi test executable"; exit 1; }
case $abi_exe in /*) ;; *) abi_exe="$root/$abi_exe" ;; esac
fmu_sources=(fmu/c/rps3_fmi2.c fmu/c/rps3_fmu_model.c fmu/c/rps3_fmu_inverse.c fmu/c/rps3_fmu_forward.c
  fmu/c/rps3_fmu_params.c fmu/c/rps3_fmu_motion.c
  generated/c/rps3_fmu_tables.c generated/c/rps3_kernels.c)
cc "${strict[@]}" "${san[@]}" -ffp-contract=off -shared -fPIC -Ifmu/c -Igenerated/c "${fmu_sources[@]}" -lm \
  -o "$work/librps3_fmu_asan.so"
preload="$(cc -print-file-name=libasan.so):$(cc -print-file-name=libubsan.so)"
step fmu-abi-asan env LD_PRELOAD="$preload" RPS3_FMU_LIB="$work/librps3_fmu_asan.so" "$abi_exe" --test-threads=2
step fmu-abi-valgrind "${valgrind[@]}" "$abi_exe" --test-threads=2

echo "sanitize: stage took $((SECONDS - stage_start)) s"
exit $status
