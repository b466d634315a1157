#!/usr/bin/env bash
# Generates the CasADi peer of the benchmarks: bench/peer/casadi_chain.py run in the bench's
# own virtual environment (target/peer-venv, casadi from PyPI), C written to target/peer/.
#
#   bash bench/peer/generate.sh        (from anywhere; paths are relative to the repository)
#
# The generated C is not committed: it is a build product of a third-party tool, pinned by
# the version below, and `cargo bench -p rps3-bench` reports the CasADi row as missing (with
# this command) until it exists. Override the locations with RPS3_PEER_VENV / RPS3_PEER_DIR.
set -euo pipefail

CASADI_VERSION=3.8.2
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="${RPS3_PEER_VENV:-$root/target/peer-venv}"
out="${RPS3_PEER_DIR:-$root/target/peer}"
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
    echo "creating $venv"
    "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import casadi, sys; sys.exit(casadi.__version__ != '$CASADI_VERSION')" 2>/dev/null; then
    echo "installing casadi==$CASADI_VERSION into $venv"
    "$venv/bin/python" -m pip install --quiet "casadi==$CASADI_VERSION"
fi
mkdir -p "$out"
"$venv/bin/python" "$root/bench/peer/casadi_chain.py" "$out" | tee "$out/stats.txt.tmp"
mv "$out/stats.txt.tmp" "$out/stats.txt"
echo "wrote $out/casadi_peer.c, $out/casadi_peer.h"
