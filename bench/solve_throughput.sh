#!/usr/bin/env bash
# Issue 7 section 3: `rpsgen solve` end to end on trajectory files of 100,000 and 1,000,000
# rows (and the built-in paper trajectory of 1,000,000 rows): rows per second and peak
# memory (maximum resident set size, /usr/bin/time -v), which must not grow with the rows.
#
#   bash bench/solve_throughput.sh        (builds rpsgen --release into $CARGO_TARGET_DIR)
#
# Output: one line per run, and TSV in $TARGET/solve/throughput.tsv.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
out="$target/solve"
mkdir -p "$out"
cd "$root"
[ -x /usr/bin/time ] || { echo "error: /usr/bin/time not found (apt-get install time)" >&2; exit 1; }

cargo build --quiet --release -p rpsgen
cargo build --quiet --release -p rps3-bench --example trajectory_csv
rpsgen="$target/release/rpsgen"

# run NAME ROWS ARGS... -> seconds, rows/s, max RSS
run() {
    local name=$1 rows=$2; shift 2
    /usr/bin/time -v -o "$out/$name.time" "$rpsgen" solve "$@" --output "$out/$name.out.csv"
    local wall rss lines
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s }' "$out/$name.time")
    rss=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$out/$name.time")
    lines=$(($(wc -l < "$out/$name.out.csv") - 1))
    [ "$lines" -eq "$rows" ] || { echo "error: $name: expected $rows output rows, got $lines" >&2; exit 1; }
    local rate
    rate=$(awk -v r="$rows" -v w="$wall" 'BEGIN { printf "%.0f", (w > 0 ? r / w : 0) }')
    printf "%-14s %9d rows  %7.2f s  %10s rows/s  max RSS %7d kB\n" "$name" "$rows" "$wall" "$rate" "$rss"
    printf "%s\t%d\t%s\t%s\t%s\n" "$name" "$rows" "$wall" "$rate" "$rss" >> "$out/throughput.tsv.tmp"
    rm -f "$out/$name.out.csv"
}

: > "$out/throughput.tsv.tmp"
for rows in 100000 1000000; do
    [ -f "$out/traj-$rows.csv" ] || "$target/release/examples/trajectory_csv" "$rows" "$out/traj-$rows.csv"
    run "file-$rows" "$rows" --trajectory "$out/traj-$rows.csv"
done
# 1,000,000 rows of the built-in trajectory: t = 0, 1e-5, ..., 9.99999 s.
run paper-1000000 1000000 --paper --t-end 9.999995 --dt 0.00001
mv "$out/throughput.tsv.tmp" "$out/throughput.tsv"
