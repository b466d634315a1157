#!/usr/bin/env bash
# Instructions per evaluation of each kernel, counted by valgrind's callgrind (repeatable,
# unlike wall time on a shared machine):
#
#   bash bench/callgrind.sh [N]          (N evaluations per run, default 20000)
#
# Rows: the generated C kernel (generated/c), the two CasADi peers (target/peer, from
# bench/peer/generate.sh: the chain as written and the structured one; each skipped with the
# reason when absent), the generated Rust kernel,
# rps3_generated's safe API and the reference solver (bench/examples/callgrind_rust.rs).
# The C kernels are compiled in their own translation unit with the flags the `cc` crate
# uses for the criterion rows (-O3 ...), so they are not inlined into the driver loop.
# callgrind counts only inside the kernel function (--toggle-collect), callees included
# (sin, cos, sqrt of libm); each count is (I(2N) - I(N)) / N, which cancels the one-off cost
# of the first call (lazy binding of libm's symbols). "self" is the kernel's own code only.
#
# Output: one line per row, `row kernel instructions/eval self/eval`, and the same as
# TSV in $out/instructions.tsv for bench/run.sh.
set -euo pipefail

n="${1:-20000}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
out="$target/callgrind"
peer="${RPS3_PEER_DIR:-$root/target/peer}"
cc="${CC:-cc}"
# The flags the cc crate passes in build.rs at opt_level(3) on x86-64 Linux.
cflags=(-O3 -ffunction-sections -fdata-sections -fPIC -g -fno-omit-frame-pointer -m64 -march=x86-64 -std=c99 -w)
# The *_v3 rows: the same with AVX2 (x86-64-v3); -std=c99 keeps gcc from contracting into FMA.
cflags_v3=("${cflags[@]/-march=x86-64/-march=x86-64-v3}")

command -v valgrind >/dev/null || { echo "error: valgrind not found (apt-get install valgrind)" >&2; exit 1; }
mkdir -p "$out"
cd "$root"

cargo build --quiet --release -p rps3-bench --example c_inputs --example callgrind_rust
"$target/release/examples/c_inputs" > "$out/inputs.h.tmp" && mv "$out/inputs.h.tmp" "$out/inputs.h"

# build NAME DEFINE KERNEL_SOURCE_DIR KERNEL_SOURCE (a NAME ending in _v3: with cflags_v3)
build() {
    local name=$1 define=$2 dir=$3 src=$4 flags=("${cflags[@]}")
    [[ $name == *_v3 ]] && flags=("${cflags_v3[@]}")
    "$cc" "${flags[@]}" -I "$dir" -c "$dir/$src" -o "$out/$name-kernel.o"
    "$cc" "${flags[@]}" -D"$define" -I "$dir" -I "$out" -c bench/callgrind/driver.c -o "$out/$name-driver.o"
    "$cc" "$out/$name-driver.o" "$out/$name-kernel.o" -lm -o "$out/$name"
}

# count EXE FUNCTION ARG N -> "inclusive self" instructions collected inside FUNCTION.
count() {
    local exe=$1 fn=$2 arg=$3 runs=$4 file="$out/callgrind.$(basename "${1// /-}").$3.$4.out"
    # $exe may carry leading arguments (the Rust driver's row), hence unquoted.
    # shellcheck disable=SC2086
    valgrind --tool=callgrind --toggle-collect="$fn" --callgrind-out-file="$file" $exe "$arg" "$runs" >/dev/null 2>"$file.log"
    local total self
    total=$(awk '!done && /^(summary|totals):/ { print $2; done = 1 }' "$file")
    self=$(callgrind_annotate --inclusive=no --threshold=100 "$file" 2>/dev/null \
        | awk -v f="$fn" 'BEGIN { gsub(/\*/, "", f) } !done && index($0, f) && $1 ~ /^[0-9,]+$/ { gsub(/,/, "", $1); print $1; done = 1 }')
    echo "${total:-0} ${self:-0}"
}

# row NAME EXE FUNCTION ARG -> per-evaluation counts from runs of N and 2N evaluations.
row() {
    local name=$1 exe=$2 fn=$3 arg=$4
    read -r t1 s1 < <(count "$exe" "$fn" "$arg" "$n")
    read -r t2 s2 < <(count "$exe" "$fn" "$arg" $((2 * n)))
    local per self
    per=$(( (t2 - t1 + n / 2) / n ))
    self=$(( (s2 - s1 + n / 2) / n ))
    printf "%-22s %-8s %8d instructions/eval (self %d)\n" "$name" "$arg" "$per" "$self"
    printf "%s\t%s\t%d\t%d\n" "$name" "$arg" "$per" "$self" >> "$out/instructions.tsv.tmp"
}

: > "$out/instructions.tsv.tmp"
build generated_c_kernel GENERATED generated/c rps3_kernels.c
row generated_c_kernel "$out/generated_c_kernel" rps3_kernel_inverse inverse
row generated_c_kernel "$out/generated_c_kernel" rps3_kernel_forward forward
row generated_c_kernel "$out/generated_c_kernel" rps3_kernel_linearize linearize
# The parameter-hoisted kernels, at the baseline target and at x86-64-v3.
for name in generated_c_prepared generated_c_prepared_v3; do
    build "$name" GENERATED_PREPARED generated/c rps3_kernels.c
    row "$name" "$out/$name" rps3_kernel_inverse_prepared inverse
    row "$name" "$out/$name" rps3_kernel_forward_prepared forward
done
# The two CasADi formulations: row, driver define, source, function prefix.
for peer_row in "casadi_c CASADI casadi_peer casadi" "casadi_structured_c CASADI_STRUCTURED casadi_structured casadi_structured" \
    "casadi_structured_c_v3 CASADI_STRUCTURED casadi_structured casadi_structured"; do
    read -r name define src prefix <<< "$peer_row"
    if [ -f "$peer/$src.c" ]; then
        build "$name" "$define" "$peer" "$src.c"
        row "$name" "$out/$name" "${prefix}_inverse" inverse
        row "$name" "$out/$name" "${prefix}_forward" forward
    else
        echo "$name: missing: $peer/$src.c does not exist (run bash bench/peer/generate.sh)"
    fi
done
rust="$target/release/examples/callgrind_rust"
for k in inverse forward; do
    row generated_rust_kernel "$rust kernel" "*eval_kernel_$k*" "$k"
    row generated_rust "$rust api" "*eval_api_$k*" "$k"
    # The checked *_flat functions' kernel: the CPU-dispatched copy (AVX2+FMA where the CPU
    # has it), counted inside the dispatched function.
    row generated_rust_dispatched "$rust flat" "*${k}_hoisted*" "$k"
    row reference "$rust reference" "*eval_reference_$k*" "$k"
done
# The linearization kernel (A, B), whose target is 3x one forward evaluation (the rows above).
row generated_rust_kernel "$rust kernel" "*eval_kernel_linearize*" linearize
mv "$out/instructions.tsv.tmp" "$out/instructions.tsv"
echo "(N = $n; $("$cc" --version | head -1); $(valgrind --version))"
