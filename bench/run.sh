#!/usr/bin/env bash
# The whole benchmark, side by side in one run, and the table of docs/benchmarks.md:
#
#   bash bench/run.sh [--docs]     (--docs: also rewrite the results block of docs/benchmarks.md)
#
# 1. bench/peer/generate.sh makes the CasADi peer (needs python3 and PyPI; if it fails the
#    CasADi row is reported missing and the rest still runs);
# 2. cargo bench -p rps3-bench: criterion, every row checked against the reference first;
#    then the interleaved run (benches/interleaved.rs): ratios robust to a noisy machine;
#    then the batch rows (benches/batch.rs);
# 3. bench/callgrind.sh: instructions per evaluation;
# 4. bench/solve_throughput.sh: `rpsgen solve` rows/s and peak memory on 1e5 and 1e6 rows;
# 5. bench/table.py: the markdown tables (printed, and written to $TARGET/bench-table.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
cd "$root"

bash bench/peer/generate.sh || echo "warning: CasADi peer not generated; its row will be missing" >&2
cargo bench -p rps3-bench --bench engines 2>&1 | tee "$target/bench-criterion.log" \
    | grep -E '^(checked|missing|error)|time:|^(inverse|forward)_dynamics/'
cargo bench -p rps3-bench --bench interleaved 2>&1 | tee "$target/bench-interleaved.log" | grep -vE '^\s*(Compiling|Finished|Running)'
cargo bench -p rps3-bench --bench batch 2>&1 | tee "$target/bench-batch.log" \
    | grep -E '^(error)|time:|thrpt:|^inverse_batch/'
bash bench/callgrind.sh
bash bench/solve_throughput.sh
docs=()
[ "${1:-}" = "--docs" ] && docs=(--docs docs/benchmarks.md)
python3 bench/table.py "$target" "${docs[@]}" | tee "$target/bench-table.md.tmp"
mv "$target/bench-table.md.tmp" "$target/bench-table.md"
