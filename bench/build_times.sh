#!/usr/bin/env bash
# Issue 3 section 6, the generator's own costs: the time to emit all kernels (`rpsgen emit`,
# best of 5 runs of each target) and a release build of generated/ (rps3-generated, whose
# proc-macro expands the kernels) from a clean target folder, with its dependencies.
#
#   bash bench/build_times.sh
#
# Output: one line each, and TSV in $TARGET/build_times.tsv. The clean build uses its own
# folder ($TARGET/clean-generated), deleted first; the machine has 2 cores, so a busy
# machine inflates this number (the load average is printed alongside).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
cd "$root"

cargo build --quiet --release -p rpsgen
rpsgen="$target/release/rpsgen"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

best=""
for target_lang in c rust; do
    for _ in 1 2 3 4 5; do
        s=$(date +%s.%N)
        "$rpsgen" emit "$target_lang" --out "$tmp/$target_lang" >/dev/null
        e=$(date +%s.%N)
        t=$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.3f", e - s }')
        best=$(awk -v a="${best:-1e9}" -v b="$t" 'BEGIN { print (b < a ? b : a) }')
    done
    printf "emit %-4s best of 5: %s s\n" "$target_lang" "$best"
    printf "emit_%s\t%s\n" "$target_lang" "$best" >> "$tmp/times.tsv"
    best=""
done
"$rpsgen" emit c --out "$tmp/c" --stats | grep -v '^wrote' | tee "$target/emit_stats.txt.tmp"
mv "$target/emit_stats.txt.tmp" "$target/emit_stats.txt"

clean="$target/clean-generated"
rm -rf "$clean"
load=$(cut -d' ' -f1 /proc/loadavg)
s=$(date +%s.%N)
CARGO_TARGET_DIR="$clean" cargo build --quiet --release -p rps3-generated
e=$(date +%s.%N)
t=$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.1f", e - s }')
echo "release build of rps3-generated from clean: $t s (load average before: $load)"
printf "clean_release_build\t%s\t%s\n" "$t" "$load" >> "$tmp/times.tsv"
rm -rf "$clean"
mv "$tmp/times.tsv" "$target/build_times.tsv"
