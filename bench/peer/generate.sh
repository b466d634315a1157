#!/usr/bin/env bash
# Generates the CasADi peers of the benchmarks, in the bench's own virtual environment
# (target/peer-venv, casadi and pandas from PyPI), C written to target/peer/:
#   bench/peer/casadi_chain.py       the chain as the paper writes it -> casadi_peer.c
#   bench/peer/casadi_structured.py  F = -JA^-T J2A^T sum_b J_b^T W_b  -> casadi_structured.c
# pandas is for bench/peer/solve_peer.py (the peer of `rpsgen solve`, bench/solve_throughput.sh).
#
#   bash bench/peer/generate.sh        (from anywhere; paths are relative to the repository)
#
# The generated C is not committed: it is a build product of a third-party tool, pinned by
# the versions below, and `cargo bench -p rps3-bench` reports the CasADi rows as missing (with
# this command) until they exist. Override the locations with RPS3_PEER_VENV / RPS3_PEER_DIR.
set -euo pipefail

CASADI_VERSION=3.8.2
PANDAS_VERSION=3.1.2
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="${RPS3_PEER_VENV:-$root/target/peer-venv}"
out="${RPS3_PEER_DIR:-$root/target/peer}"
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
    echo "creating $venv"
    "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import casadi, pandas, sys; sys.exit(casadi.__version__ != '$CASADI_VERSION' or pandas.__version__ != '$PANDAS_VERSION')" 2>/dev/null; then
    echo "installing casadi==$CASADI_VERSION pandas==$PANDAS_VERSION into $venv"
    "$venv/bin/python" -m pip install --quiet "casadi==$CASADI_VERSION" "pandas==$PANDAS_VERSION"
fi
mkdir -p "$out"
{
    "$venv/bin/python" "$root/bench/peer/casadi_chain.py" "$out"
    "$venv/bin/python" "$root/bench/peer/casadi_structured.py" "$out"
} | tee "$out/stats.txt.tmp"
mv "$out/stats.txt.tmp" "$out/stats.txt"
echo "wrote $out/casadi_peer.c, $out/casadi_peer.h, $out/casadi_structured.c, $out/casadi_structured.h"
