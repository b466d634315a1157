#!/usr/bin/env bash
# Issue 7 section 3: `rpsgen solve` end to end on trajectory files of 100,000 and 1,000,000
# rows (and the built-in paper trajectory of 1,000,000 rows): rows per second and peak
# memory (maximum resident set size, /usr/bin/time -v), which must not grow with the rows.
# Issue 16: on the same files, in the same run, the peer pipeline a CasADi user would write
# (bench/peer/solve_peer.py: pandas read_csv, the structured CasADi inverse mapped over the
# rows, to_csv), run in the peer venv of bench/peer/generate.sh; its output is checked against
# rpsgen's (1e-10 relative) before its numbers are kept. Without the venv the peer is skipped.
#
#   bash bench/solve_throughput.sh        (builds rpsgen --release into $CARGO_TARGET_DIR)
#
# Output: one line per run, and TSV in $TARGET/solve/throughput.tsv (name, rows, wall s,
# rows/s, max RSS kB; the peer's runs are named peer-file-N).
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

venv="${RPS3_PEER_VENV:-$root/target/peer-venv}"

# run NAME ROWS OUTPUT COMMAND... -> seconds, rows/s, max RSS of COMMAND, which writes OUTPUT.
run() {
    local name=$1 rows=$2 output=$3; shift 3
    /usr/bin/time -v -o "$out/$name.time" "$@"
    local wall rss lines
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; print s }' "$out/$name.time")
    rss=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$out/$name.time")
    lines=$(($(wc -l < "$output") - 1))
    [ "$lines" -eq "$rows" ] || { echo "error: $name: expected $rows output rows, got $lines" >&2; exit 1; }
    local rate
    rate=$(awk -v r="$rows" -v w="$wall" 'BEGIN { printf "%.0f", (w > 0 ? r / w : 0) }')
    printf "%-19s %9d rows  %7.2f s  %10s rows/s  max RSS %7d kB\n" "$name" "$rows" "$wall" "$rate" "$rss"
    printf "%s\t%d\t%s\t%s\t%s\n" "$name" "$rows" "$wall" "$rate" "$rss" >> "$out/throughput.tsv.tmp"
}

: > "$out/throughput.tsv.tmp"
for rows in 100000 1000000; do
    [ -f "$out/traj-$rows.csv" ] || "$target/release/examples/trajectory_csv" "$rows" "$out/traj-$rows.csv"
    run "file-$rows" "$rows" "$out/file-$rows.out.csv" \
        "$rpsgen" solve --trajectory "$out/traj-$rows.csv" --output "$out/file-$rows.out.csv"
    if [ -x "$venv/bin/python" ]; then
        run "peer-file-$rows" "$rows" "$out/peer-file-$rows.out.csv" \
            "$venv/bin/python" bench/peer/solve_peer.py "$out/traj-$rows.csv" "$out/peer-file-$rows.out.csv"
        "$venv/bin/python" bench/peer/solve_peer.py --compare "$out/peer-file-$rows.out.csv" "$out/file-$rows.out.csv" \
            || { echo "error: the peer pipeline computes other numbers than rpsgen solve" >&2; exit 1; }
        rm -f "$out/peer-file-$rows.out.csv"
    else
        echo "peer-file-$rows: missing: $venv does not exist (run bash bench/peer/generate.sh)"
    fi
    rm -f "$out/file-$rows.out.csv"
done
# 1,000,000 rows of the built-in trajectory: t = 0, 1e-5, ..., 9.99999 s.
run paper-1000000 1000000 "$out/paper-1000000.out.csv" \
    "$rpsgen" solve --paper --t-end 9.999995 --dt 0.00001 --output "$out/paper-1000000.out.csv"
rm -f "$out/paper-1000000.out.csv"
mv "$out/throughput.tsv.tmp" "$out/throughput.tsv"
