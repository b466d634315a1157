"""The structured CasADi peer: the same chain as casadi_chain.py (MODEL.md sections 2-7, the
same kinematics, wrenches and exact time derivatives), combined the way a careful CasADi user
would combine it instead of as the paper writes it:

    F = -JA^-T J2A^T sum_b J_b^T W_b        (b = platform, 3 cylinders, 3 pistons; J_B = E)

The virtual work of every body is gathered in platform-twist space first (each wrench mapped
by its own 6x6 Jacobian J_ci, J_pi), brought to q space by one J2A^T, and the 3x3 system
JA^T F = -(...) is solved with casadi.solve instead of forming J-bar = J2A inv(JA) and the
six 6x3 J-bar_b = J_b J-bar. Forward dynamics from this inverse: M = dF/dqdd, h = F(qdd = 0),
qdd = solve(M, F - h). CSE on, as for the as-written peer.

Usage: casadi_structured.py OUT_DIR

Writes OUT_DIR/casadi_structured.c and .h with casadi_structured_inverse(p[45], s[9]) ->
out[17] and casadi_structured_forward(p[45], q[3], qd[3], force[3]) -> out[20], in the
layouts of casadi_chain.py's functions (the generated kernels' outputs, same order).
"""

import sys

import casadi as ca

from casadi_chain import (forward_function, inverse_function, kinematics, leg_bodies, outputs,
                          platform_wrench, write_c)

GENERATED_C = "casadi_structured.c"


def structured_chain(p, q, qd, qdd):
    """F = -JA^-T J2A^T (W_B + sum_i J_ci^T W_ci + J_pi^T W_pi), and the leg kinematics."""
    kin = kinematics(p, q, qd, qdd)
    wrench = platform_wrench(kin)
    for leg in kin["legs"]:
        for J_b, W_b in leg_bodies(kin, leg):
            wrench = wrench + ca.mtimes(J_b.T, W_b)
    F = -ca.solve(kin["JA"].T, ca.mtimes(kin["J2A"].T, wrench))
    return outputs(kin, F)


def build():
    inverse = inverse_function("casadi_structured_inverse", structured_chain)
    forward = forward_function("casadi_structured_forward", structured_chain, ca.solve)
    return inverse, forward


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: casadi_structured.py OUT_DIR")
    write_c(build(), GENERATED_C, sys.argv[1])


if __name__ == "__main__":
    main()
