"""The benchmark peer: the 3-RPS chain of MODEL.md sections 2-7 built in CasADi SX and
code-generated to C with CasADi's common-subexpression elimination.

Usage: casadi_chain.py OUT_DIR

Writes OUT_DIR/casadi_peer.c and OUT_DIR/casadi_peer.h with two functions:

    casadi_inverse(p[45], s[9]) -> out[17]   force, leg_len, leg_rate, leg_acc, x, y, xd, yd, det_ja
    casadi_forward(p[45], q[3], qd[3], force[3]) -> out[20]
                                             qdd, M (row-major), h, leg_len, det_ja, det_m

in the same layouts as the generated kernels (rps3_model::PARAM_NAMES, STATE_NAMES), so the
benchmark can compare them element by element. The chain is written the way a CasADi user
would write it from the paper: literal J2A, J1A, JA, J-bar, J_ci, J_pi matrices, and every
acceleration as the exact time derivative of its velocity expression along (q, qd, qdd) with
casadi.jtimes (forward-mode AD on the expression graph; no finite differences).

The kinematics and wrenches (kinematics, platform_wrench, leg_bodies) and the two functions'
construction (inverse_function, forward_function, write_c) are shared with the structured
formulation, casadi_structured.py, which differs only in how section 6 combines the bodies.
"""

import os
import shutil
import sys
import tempfile

import casadi as ca

N_PARAMS = 45
GENERATED_C = "casadi_peer.c"


def ddt(expr, x, xdot):
    """Exact time derivative of expr(q, qd) along x = [q; qd] with rate xdot = [qd; qdd]."""
    return ca.jtimes(expr, x, xdot)


def skew(v):
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]),
        ca.horzcat(v[2], 0, -v[0]),
        ca.horzcat(-v[1], v[0], 0),
    )


def blocks(a, b, c, d):
    return ca.vertcat(ca.horzcat(a, b), ca.horzcat(c, d))


def unpack(p):
    """The flat layout of rps3_model::PARAM_NAMES (model/src/layout.rs)."""
    return {
        "g": p[0:3],
        "m_b": p[3],
        "I_B": ca.reshape(p[4:13], 3, 3).T,  # row-major in the layout
        "F_W": p[13:16],
        "N_W": p[16:19],
        "m_c": p[19],
        "h_c": p[20],
        "It_c": p[21],
        "Ia_c": p[22],
        "m_p": p[23],
        "h_p": p[24],
        "It_p": p[25],
        "Ia_p": p[26],
        "a": [p[27 + 6 * i: 30 + 6 * i] for i in range(3)],
        "b": [p[30 + 6 * i: 33 + 6 * i] for i in range(3)],
    }


def kinematics(p, q, qd, qdd):
    """MODEL.md sections 2-4: pose, J2A, J1A, JA, the legs' velocities, and d(), the exact
    time derivative along (q, qd, qdd). Shared by both formulations of the peer."""
    k = unpack(p)
    z, beta, gamma = q[0], q[1], q[2]
    x_all = ca.vertcat(q, qd)
    xdot_all = ca.vertcat(qd, qdd)
    d = lambda e: ddt(e, x_all, xdot_all)

    cb, sb, cg, sg = ca.cos(beta), ca.sin(beta), ca.cos(gamma), ca.sin(gamma)
    # Section 2: R = Ry(beta) Rx(gamma); x, y from the revolute-joint planes.
    R = ca.vertcat(
        ca.horzcat(cb, sb * sg, sb * cg),
        ca.horzcat(0, cg, -sg),
        ca.horzcat(-sb, cb * sg, cb * cg),
    )
    a, b = k["a"], k["b"]
    x = a[0][0] - ca.mtimes(R[0, :], b[0])
    y = a[1][1] - ca.mtimes(R[1, :], b[1])
    P = ca.vertcat(x, y, z)

    # Section 3: J2A with the exact partials of x and y; twist = J2A qd.
    J2A = ca.vertcat(
        ca.jacobian(x, q),
        ca.jacobian(y, q),
        ca.horzcat(1, 0, 0),
        ca.horzcat(0, 0, cb),
        ca.horzcat(0, 1, 0),
        ca.horzcat(0, 0, -sb),
    )
    twist = ca.mtimes(J2A, qd)
    V_B, w_B = twist[0:3], twist[3:6]

    legs = []
    J1A_rows = []
    for i in range(3):
        r = ca.mtimes(R, b[i])
        L = P + r - a[i]
        l = ca.norm_2(L)
        s = L / l
        V_b = V_B + ca.cross(w_B, r)
        ld = ca.dot(s, V_b)
        w = ca.cross(s, V_b) / l
        V_c = k["h_c"] * ca.cross(w, s)
        V_p = (l - k["h_p"]) * ca.cross(w, s) + ld * s
        J1A_rows.append(ca.horzcat(s.T, ca.cross(r, s).T))
        legs.append(dict(r=r, l=l, s=s, ld=ld, w=w, V_c=V_c, V_p=V_p))
    J1A = ca.vertcat(*J1A_rows)
    JA = ca.mtimes(J1A, J2A)
    return dict(k=k, d=d, R=R, x=x, y=y, J2A=J2A, V_B=V_B, w_B=w_B, legs=legs, JA=JA,
                det_ja=ca.det(JA))


def platform_wrench(kin):
    """W_B of MODEL.md section 5 (accelerations are exact time derivatives)."""
    k, d, R, V_B, w_B = kin["k"], kin["d"], kin["R"], kin["V_B"], kin["w_B"]
    g = k["g"]
    I_A = ca.mtimes([R, k["I_B"], R.T])
    a_B, e_B = d(V_B), d(w_B)
    return ca.vertcat(
        -k["m_b"] * a_B + k["m_b"] * g + ca.mtimes(R, k["F_W"]),
        -ca.mtimes(I_A, e_B) - ca.cross(w_B, ca.mtimes(I_A, w_B)) + ca.mtimes(R, k["N_W"]),
    )


def leg_bodies(kin, leg):
    """The cylinder's and the piston's (J, W) of one leg: J_ci, J_pi of MODEL.md section 3
    (twist of the platform to the body's [V; w]) and W_ci, W_pi of section 5."""
    k, d = kin["k"], kin["d"]
    g = k["g"]
    E = ca.DM.eye(3)
    s, l, X, S = leg["s"], leg["l"], skew(leg["r"]), skew(leg["s"])
    S2 = ca.mtimes(S, S)
    h_c, h_p = k["h_c"], k["h_p"]
    J_c = blocks(-h_c * S2, h_c * ca.mtimes(S2, X), S, -ca.mtimes(S, X)) / l
    J_p = blocks(
        E + (h_p / l) * S2,
        -(X + (h_p / l) * ca.mtimes(S2, X)),
        S / l,
        -ca.mtimes(S, X) / l,
    )
    w, e = leg["w"], d(leg["w"])
    ss = ca.mtimes(s, s.T)
    I_c = k["It_c"] * (E - ss) + k["Ia_c"] * ss
    I_p = k["It_p"] * (E - ss) + k["Ia_p"] * ss
    W_c = ca.vertcat(
        -k["m_c"] * d(leg["V_c"]) + k["m_c"] * g,
        -ca.mtimes(I_c, e) - ca.cross(w, ca.mtimes(I_c, w)),
    )
    W_p = ca.vertcat(
        -k["m_p"] * d(leg["V_p"]) + k["m_p"] * g,
        -ca.mtimes(I_p, e) - ca.cross(w, ca.mtimes(I_p, w)),
    )
    return (J_c, W_c), (J_p, W_p)


def outputs(kin, F):
    """The inverse kernel's outputs besides F, from the kinematics."""
    legs, d = kin["legs"], kin["d"]
    return dict(
        F=F,
        leg_len=ca.vertcat(*[leg["l"] for leg in legs]),
        leg_rate=ca.vertcat(*[leg["ld"] for leg in legs]),
        leg_acc=ca.vertcat(*[d(leg["ld"]) for leg in legs]),
        x=kin["x"], y=kin["y"], xd=kin["V_B"][0], yd=kin["V_B"][1], det_ja=kin["det_ja"],
    )


def chain(p, q, qd, qdd):
    """Driving forces and leg kinematics of MODEL.md sections 2-6 as SX expressions, as
    written in the paper: J-bar = J2A inv(JA) formed explicitly, every body's wrench mapped
    by its own 6x3 J-bar_b = J_b J-bar."""
    kin = kinematics(p, q, qd, qdd)
    Jbar = ca.mtimes(kin["J2A"], ca.inv_minor(kin["JA"]))
    # Section 6: improved virtual work.
    F = -ca.mtimes(Jbar.T, platform_wrench(kin))
    for leg in kin["legs"]:
        for J_b, W_b in leg_bodies(kin, leg):
            F = F - ca.mtimes(ca.mtimes(J_b, Jbar).T, W_b)
    return outputs(kin, F)


def inverse_function(name, chain_fn):
    """The inverse kernel's function: (p[45], s[9]) -> out[17]."""
    p = ca.SX.sym("p", N_PARAMS)
    st = ca.SX.sym("s", 9)
    c = chain_fn(p, st[0:3], st[3:6], st[6:9])
    out = ca.vertcat(
        c["F"], c["leg_len"], c["leg_rate"], c["leg_acc"], c["x"], c["y"], c["xd"], c["yd"], c["det_ja"]
    )
    return ca.Function(name, [p, st], [out], ["p", "s"], ["out"], {"cse": True})


def forward_function(name, chain_fn, solve):
    """The forward kernel's function: (p[45], q[3], qd[3], force[3]) -> out[20]. Section 7:
    F is affine in qdd: M = dF/dqdd, h = F(qdd = 0), qdd = solve(M, F_in - h)."""
    p = ca.SX.sym("p", N_PARAMS)
    qf = ca.SX.sym("q", 3)
    qdf = ca.SX.sym("qd", 3)
    force = ca.SX.sym("force", 3)
    a = ca.SX.sym("qdd", 3)
    cf = chain_fn(p, qf, qdf, a)
    M = ca.jacobian(cf["F"], a)
    h = ca.substitute(cf["F"], a, ca.DM.zeros(3))
    M = ca.substitute(M, a, ca.DM.zeros(3))
    det_m = ca.det(M)
    acc = solve(M, force - h)
    out = ca.vertcat(acc, ca.reshape(M.T, 9, 1), h, cf["leg_len"], cf["det_ja"], det_m)
    return ca.Function(name, [p, qf, qdf, force], [out], ["p", "q", "qd", "force"], ["out"], {"cse": True})


def build():
    inverse = inverse_function("casadi_inverse", chain)
    forward = forward_function("casadi_forward", chain, lambda M, b: ca.mtimes(ca.inv_minor(M), b))
    return inverse, forward


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: casadi_chain.py OUT_DIR")
    write_c(build(), GENERATED_C, sys.argv[1])


def write_c(functions, c_name, out_dir):
    """Code-generates functions into OUT_DIR/c_name and its header (CodeGenerator with
    `with_header`), then prints each function's operation count."""
    os.makedirs(out_dir, exist_ok=True)
    h_name = os.path.splitext(c_name)[0] + ".h"
    cg = ca.CodeGenerator(c_name, {"with_header": True})
    for f in functions:
        cg.add(f)
    # CodeGenerator writes into the current directory: generate into a fresh folder beside
    # the destination, then rename each file into place, so a failed run never leaves a
    # half-written peer for the benchmark's build script to compile.
    tmp = tempfile.mkdtemp(prefix=".casadi-", dir=out_dir)
    cwd = os.getcwd()
    try:
        os.chdir(tmp)
        cg.generate()
        os.chdir(cwd)
        for name in (h_name, c_name):
            os.replace(os.path.join(tmp, name), os.path.join(out_dir, name))
    finally:
        os.chdir(cwd)
        shutil.rmtree(tmp, ignore_errors=True)
    for f in functions:
        print(f"{f.name()}: {operation_count(f)} operations after CSE "
              f"({f.n_instructions()} SX instructions with loads and stores), casadi {ca.__version__}")


def operation_count(f):
    """Arithmetic and math operations of an SX function: its instructions less the input
    loads, output stores and constants (the count comparable with the generated kernel's)."""
    io = (ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST)
    return sum(1 for k in range(f.n_instructions()) if f.instruction_id(k) not in io)


if __name__ == "__main__":
    main()
