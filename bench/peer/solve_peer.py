"""The peer of `rpsgen solve`: the pipeline a CasADi user would write for the same job.

    solve_peer.py TRAJECTORY.csv OUTPUT.csv [--params FILE.toml] [--formulation structured|chain]
    solve_peer.py --compare A.csv B.csv

pandas `read_csv` of the trajectory file `rpsgen solve --trajectory` reads (columns t, z,
beta, gamma, zd, betad, gammad, zdd, betadd, gammadd, any order), the CasADi inverse dynamics
(the structured formulation of casadi_structured.py by default, the SX function evaluated
numerically) mapped over all rows with `Function.map(n, "serial")`, and `to_csv` of the same
columns `rpsgen solve` writes, in its order. The parameters come from the same TOML file
(default: params/paper.toml, rpsgen's embedded default), read with tomllib into the flat
layout of rps3_model::PARAM_NAMES. Everything a user's script pays is inside the run: the
imports, building the SX function, parsing, the map and the writing. Unlike `rpsgen solve`,
it checks no pose against the workspace limits.

--compare checks that two solve outputs agree (1e-10 relative per quantity, like the
benchmark's check of the kernels; exit status 1 when they do not), so the benchmark never
times a pipeline that computes other numbers.

Run in the peer venv (bench/peer/generate.sh makes it): bench/solve_throughput.sh does.
"""

import os
import sys
import tomllib

import casadi as ca
import numpy as np
import pandas as pd

import casadi_chain
import casadi_structured

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
STATE = ["z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"]
# The inverse functions' outputs (casadi_chain.inverse_function), in their order ...
OUTPUTS = ["F1", "F2", "F3", "L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "Ldd1", "Ldd2", "Ldd3",
           "x", "y", "xd", "yd", "detJA"]
# ... and the columns of `rpsgen solve --outputs motion`, in its order.
COLUMNS = ["t", "F1", "F2", "F3", "L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y", "detJA",
           "Ldd1", "Ldd2", "Ldd3", "xd", "yd"]
# Quantities compared together by --compare (the scale of the relative error).
GROUPS = [["F1", "F2", "F3"], ["L1", "L2", "L3"], ["Ld1", "Ld2", "Ld3"], ["x", "y"], ["detJA"],
          ["Ldd1", "Ldd2", "Ldd3"], ["xd", "yd"]]
REL_TOL = 1e-10


def params(path):
    """The 45 parameters of a TOML parameter file (MODEL.md section 8), flat layout."""
    with open(path, "rb") as f:
        k = tomllib.load(f)
    pl, cy, pi = k["platform"], k["cylinder"], k["piston"]
    flat = list(k.get("gravity", [0.0, 0.0, -9.81]))
    flat += [pl["mass"], *np.ravel(pl["inertia"]), *pl.get("external_force", [0.0] * 3),
             *pl.get("external_torque", [0.0] * 3)]
    for part in (cy, pi):
        com = part["com_from_base"] if part is cy else part["com_from_tip"]
        flat += [part["mass"], com, part["inertia_transverse"], part["inertia_axial"]]
    for leg in k["leg"]:
        flat += [*leg["base"], *leg["platform"]]
    if len(flat) != casadi_chain.N_PARAMS:
        sys.exit(f"error: {path}: {len(flat)} parameters, expected {casadi_chain.N_PARAMS}")
    return np.array(flat, dtype=float)


def solve(trajectory, output, param_file, formulation):
    df = pd.read_csv(trajectory)
    module = casadi_structured if formulation == "structured" else casadi_chain
    inverse, _ = module.build()
    mapped = inverse.map(len(df), "serial")
    # One column per row: the states as a 9 x n matrix, the parameters broadcast.
    out = mapped(params(param_file), df[STATE].to_numpy().T)
    result = pd.DataFrame(np.asarray(out).T, columns=OUTPUTS)
    result.insert(0, "t", df["t"].to_numpy())
    result[COLUMNS].to_csv(output, index=False)


def compare(a, b):
    x, y = pd.read_csv(a), pd.read_csv(b)
    if list(x.columns) != list(y.columns) or len(x) != len(y):
        sys.exit(f"error: {a} and {b} differ in columns or rows")
    worst = 0.0
    for group in GROUPS:
        xa, ya = x[group].to_numpy(), y[group].to_numpy()
        scale = np.maximum(np.abs(ya).max(axis=1, keepdims=True), np.finfo(float).tiny)
        worst = max(worst, float((np.abs(xa - ya) / scale).max()))
    print(f"{a} vs {b}: {len(x)} rows, largest relative error {worst:.1e}")
    if not worst <= REL_TOL:
        sys.exit(1)


def main(argv):
    if len(argv) == 3 and argv[0] == "--compare":
        return compare(argv[1], argv[2])
    args, param_file, formulation = [], os.path.join(ROOT, "params", "paper.toml"), "structured"
    it = iter(argv)
    for a in it:
        if a == "--params":
            param_file = next(it, None)
        elif a == "--formulation":
            formulation = next(it, None)
        else:
            args.append(a)
    if len(args) != 2 or param_file is None or formulation not in ("structured", "chain"):
        sys.exit(__doc__.split("\n\n")[1])
    solve(args[0], args[1], param_file, formulation)


if __name__ == "__main__":
    main(sys.argv[1:])
