"""rpsgen against MuJoCo, an independent multibody engine.

The MuJoCo model and the 12x12 solve for actuator and spherical-joint forces are in
rps3_mujoco.py. These tests check, in this order:
- that the MuJoCo model is put into exactly the intended state (the free-joint velocity
  convention, leg directions), and that the solve is well posed (rank 12, tiny residual)
  with the loop constraints closed at position, velocity and acceleration level;
- MuJoCo against the normative numbers of MODEL.md section 9 and tests/fixtures/h2_expected.csv;
- MuJoCo against `rpsgen solve` (binary: $RPSGEN, default target/release/rpsgen) on the paper
  trajectory, on random states, and on h2 (external wrench, tilted gravity): 1e-9 relative;
- that the comparison has teeth: a piston mass changed by 1% fails it;
- the joint reactions of MODEL.md section 11 (`rpsgen solve --outputs motion,reactions`):
  MuJoCo's own consistency (hinge-axis moments ~0, two ways of getting the revolute reaction),
  MuJoCo against the section's checkpoint table, MuJoCo against rpsgen on the same state sets
  (1e-9 relative to the largest reaction magnitude of the state), and the teeth of that
  comparison (a piston com offset changed by 1%, and convention errors: the sign of f_S, the
  point the moment is taken about).

Run: `.venv/bin/python -m pytest tests/python/test_mujoco.py -rP` (-rP prints the measured numbers).
A missing rpsgen binary is a test failure, not a skip.
"""

import math
import sys
import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rps3_mujoco as rm  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
PAPER_PARAMS = REPO / "params" / "paper.toml"
H2_PARAMS = REPO / "tests" / "fixtures" / "h2.toml"
H2_STATES = REPO / "tests" / "fixtures" / "h2_states.csv"
H2_EXPECTED = REPO / "tests" / "fixtures" / "h2_expected.csv"

#: Relative agreement required between rpsgen and MuJoCo, per state:
#: max_i |dF_i| / max_i |F_i|.
FORCE_RTOL = 1e-9
#: Leg lengths, rates and x, y are pure kinematics; both sides evaluate closed forms.
KINEMATICS_ATOL = 1e-12
#: Joint reactions (MODEL.md section 11), per state: max |difference| over the 27 components
#: divided by the largest magnitude of the state's nine reaction vectors (N and N m alike).
REACTION_RTOL = 1e-9
#: The section 11 checkpoint table prints 8 to 9 significant digits (9995.1244, 1520.9566):
#: its rounding alone is up to 6e-9 of the row's largest reaction.
REACTION_CHECKPOINT_RTOL = 1e-8
#: MuJoCo's own consistency, relative to the same scale: |n_R . u| (hinge axis) and the
#: difference of the two MuJoCo methods for the revolute reaction (cfrc_int, leg Newton-Euler).
MUJOCO_REACTION_CHECK = 1e-13
#: Paper trajectory for the rpsgen comparison (Table 3, 0..20 s as in the paper's Fig. 8).
PAPER_T_END, PAPER_DT = 20.0, 0.01


@pytest.fixture(scope="module")
def paper_sim():
    return rm.Rps3MuJoCo.from_file(PAPER_PARAMS)


@pytest.fixture(scope="module")
def h2_sim():
    return rm.Rps3MuJoCo.from_file(H2_PARAMS)


@pytest.fixture(scope="module")
def h2_states():
    return rm.states_from_columns(rm.read_csv(H2_STATES))


@pytest.fixture(scope="module")
def rpsgen():
    """The binary's path; a missing binary fails each test that needs it (run_rpsgen)."""
    return rm.default_rpsgen()


def run_rpsgen(rpsgen, args, tmp_path):
    """`rpsgen solve ARGS`; a missing or failing binary is a test failure with the reason."""
    try:
        return rm.run_rpsgen_solve(rpsgen, args, tmp_path)
    except rm.RpsgenError as e:
        reason = str(e)
    pytest.fail(f"{reason}\n(the MuJoCo comparison needs rpsgen; it is not skipped)", pytrace=False)


def paper_states(times):
    states = [rm.paper_state(t) for t in times]
    return tuple(np.array([s[j] for s in states]) for j in range(3))


def random_states(seed, n):
    """States around the nominal pose, inside the workspace of both robots."""
    rng = np.random.default_rng(seed)
    q = np.column_stack([rng.uniform(0.47, 0.56, n), rng.uniform(-0.04, 0.04, n), rng.uniform(-0.04, 0.04, n)])
    qd = np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(-0.08, 0.08, n), rng.uniform(-0.08, 0.08, n)])
    qdd = np.column_stack([rng.uniform(-0.5, 0.5, n), rng.uniform(-0.4, 0.4, n), rng.uniform(-0.4, 0.4, n)])
    return q, qd, qdd


def forces_of(solutions):
    return np.array([s.force for s in solutions])


def rpsgen_forces(cols):
    return np.column_stack([cols["F1"], cols["F2"], cols["F3"]])


def compare_with_rpsgen(label, solutions, cols):
    """Asserts force agreement (FORCE_RTOL) and kinematic agreement; returns the max relative error."""
    n = len(solutions)
    assert len(cols["t"]) == n, f"{label}: rpsgen wrote {len(cols['t'])} rows, expected {n}"
    rel = rm.relative_force_error(rpsgen_forces(cols), forces_of(solutions))
    worst = int(np.argmax(rel))
    kin_ours = np.array([[*s.leg_len, *s.leg_rate, s.x, s.y] for s in solutions])
    kin_theirs = np.column_stack([cols[c] for c in ("L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y")])
    if all(c in cols for c in ("Ldd1", "Ldd2", "Ldd3", "xd", "yd")):  # beyond the fixed 13 columns
        kin_ours = np.hstack([kin_ours, [[*s.leg_acc, s.xd, s.yd] for s in solutions]])
        kin_theirs = np.hstack([kin_theirs, np.column_stack([cols[c] for c in ("Ldd1", "Ldd2", "Ldd3", "xd", "yd")])])
    kin_err = float(np.max(np.abs(kin_ours - kin_theirs)))
    print(f"{label}: {n} states, max relative force difference {rel.max():.3e} (row {worst}), "
          f"max |kinematics difference| {kin_err:.3e}")
    assert rel.max() <= FORCE_RTOL, (
        f"{label}: rpsgen and MuJoCo forces differ by {rel.max():.3e} relative at row {worst} "
        f"(rpsgen {rpsgen_forces(cols)[worst]}, MuJoCo {solutions[worst].force}), tolerance {FORCE_RTOL}")
    assert kin_err <= KINEMATICS_ATOL, f"{label}: leg lengths/rates or x, y differ by {kin_err:.3e}"
    return float(rel.max())


# --------------------------------------------------------------------------------------------
# The MuJoCo side on its own
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["paper", "h2"])
def test_mujoco_model_is_as_specified(which, paper_sim, h2_sim):
    """Compiled model: masses, inertias (MuJoCo diagonalises fullinertia), gravity, no
    damping, armature, friction loss, stiffness or contacts."""
    sim = paper_sim if which == "paper" else h2_sim
    m, p = sim.model, sim.params
    assert np.all(m.dof_damping == 0) and np.all(m.dof_armature == 0) and np.all(m.dof_frictionloss == 0)
    assert np.all(m.jnt_stiffness == 0) and m.ngeom == 0
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert np.array_equal(m.opt.gravity, p.gravity)

    def inertia_in_body_frame(body):
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.body_iquat[body])
        rot = rot.reshape(3, 3)
        return rot @ np.diag(m.body_inertia[body]) @ rot.T

    assert m.body_mass[sim.platform] == p.m_B
    assert np.max(np.abs(inertia_in_body_frame(sim.platform) - p.I_B)) < 1e-12 * np.max(np.abs(p.I_B))
    assert np.max(np.abs(m.body_ipos[sim.platform])) == 0.0
    for i in range(3):
        cyl, pis = sim.cylinder_body[i], sim.piston_body[i]
        assert m.body_mass[cyl] == p.m_c and m.body_mass[pis] == p.m_p
        assert np.allclose(inertia_in_body_frame(cyl), np.diag([p.It_c, p.It_c, p.Ia_c]), rtol=1e-14, atol=0)
        assert np.allclose(inertia_in_body_frame(pis), np.diag([p.It_p, p.It_p, p.Ia_p]), rtol=1e-14, atol=0)
        assert np.array_equal(m.body_ipos[cyl], [0.0, 0.0, p.h_c])
        assert np.array_equal(m.body_ipos[pis], [0.0, 0.0, -p.h_p])


@pytest.mark.parametrize("which", ["paper", "h2"])
def test_mujoco_state_is_the_intended_one(which, paper_sim, h2_sim, h2_states):
    """qpos/qvel mean what exact_kinematics says: pose, free-joint velocity convention
    (linear in world, angular in the body frame), and legs along s_i with length l_i."""
    sim = paper_sim if which == "paper" else h2_sim
    q, qd, qdd = paper_states([0.0, 1.0, 2.5]) if which == "paper" else tuple(a[:5] for a in h2_states)
    m, d, p = sim.model, sim.data, sim.params
    for k in range(len(q)):
        kin = sim.set_state(q[k], qd[k], qdd[k])
        beta, gamma = q[k][1], q[k][2]
        cb, sb, cg, sg = math.cos(beta), math.sin(beta), math.cos(gamma), math.sin(gamma)
        R = np.array([[cb, sb * sg, sb * cg], [0.0, cg, -sg], [-sb, cb * sg, cb * cg]])
        assert np.max(np.abs(d.xmat[sim.platform].reshape(3, 3) - R)) < 1e-15
        assert np.max(np.abs(d.xpos[sim.platform] - kin.P)) < 1e-15
        vel = np.zeros(6)  # (angular, linear) in world, at the body origin (= platform com)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, sim.platform, vel, 0)
        w_B = np.array([cb * qd[k][2], qd[k][1], -sb * qd[k][2]])  # MODEL.md section 3
        assert np.max(np.abs(vel[:3] - w_B)) < 1e-15
        assert np.max(np.abs(vel[3:] - kin.qvel[:3])) < 1e-15
        for i, (s1, s2) in enumerate(sim.sites):
            L = kin.P + R @ p.b[i] - p.a[i]
            assert np.max(np.abs(d.site_xpos[s2] - p.a[i] - L)) < 1e-14, f"leg {i + 1} tip is not at b_i"
            assert abs(np.linalg.norm(L) - kin.leg_len[i]) < 1e-15


@pytest.mark.parametrize("which", ["paper", "h2", "random"])
def test_solve_is_well_posed_and_constraints_closed(which, paper_sim, h2_sim, h2_states):
    sim = h2_sim if which == "h2" else paper_sim
    if which == "paper":
        states = paper_states(np.linspace(0.0, 20.0, 41))
    elif which == "h2":
        states = h2_states
    else:
        states = random_states(8, 40)
    sols = rm.solve_many(sim, *states)
    worst = {name: max(getattr(s, name) for s in sols)
             for name in ("solve_residual", "cond", "pos_residual", "vel_residual", "acc_residual",
                          "jacobian_mismatch", "rne_mismatch")}
    ranks = sorted({s.rank for s in sols})
    print(f"{which}: {len(sols)} states, ranks {ranks}, worst: " + ", ".join(f"{k} {v:.3e}" for k, v in worst.items()))
    assert ranks == [12], f"12x12 system [B J^T] not of full rank: ranks {ranks}"
    assert worst["cond"] < 1e4
    assert worst["solve_residual"] < 1e-14
    assert worst["pos_residual"] < 1e-14  # m
    assert worst["vel_residual"] < 1e-14  # m/s
    assert worst["acc_residual"] < 1e-13  # m/s^2
    assert worst["jacobian_mismatch"] < 1e-14  # efc_J rows are J(b_i on platform) - J(tip of piston i)
    assert worst["rne_mismatch"] < 1e-13


@pytest.mark.parametrize("which", ["paper", "h2"])
def test_joint_reactions_satisfy_newton_euler(which, paper_sim, h2_sim, h2_states):
    """The solved spherical forces and MuJoCo's revolute reactions balance the bodies'
    momentum rates from exact kinematics: platform (force and moment about its com) and the
    whole robot (force); hinges transmit no moment about their axes, pistons carry F_i."""
    sim = h2_sim if which == "h2" else paper_sim
    states = h2_states if which == "h2" else paper_states(np.linspace(0.0, 20.0, 21))
    p = sim.params
    m_total = p.m_B + 3.0 * (p.m_c + p.m_p)
    worst = dict(platform_force=0.0, platform_moment=0.0, robot_force=0.0, hinge_axis_moment=0.0,
                 piston_axial=0.0)
    for k in range(len(states[0])):
        q, qd, qdd = (a[k] for a in states)
        sol = sim.solve(q, qd, qdd)
        kin = rm.exact_kinematics(p, q, qd, qdd)
        R = kin.R
        a_B = kin.qacc[:3]
        w = R @ kin.qvel[3:6]
        e = R @ kin.qacc[3:6]
        I_A = R @ p.I_B @ R.T
        scale = m_total * np.linalg.norm(p.gravity)
        f_plat = sol.joint_force.sum(axis=0) + p.m_B * p.gravity + R @ p.F_W - p.m_B * a_B
        r = (R @ p.b.T).T
        m_plat = (np.cross(r, sol.joint_force).sum(axis=0) + R @ p.N_W - I_A @ e - np.cross(w, I_A @ w))
        f_robot = (sol.revolute_force.sum(axis=0) + m_total * p.gravity + R @ p.F_W - p.m_B * a_B
                   - p.m_c * kin.cylinder_com_acc.sum(axis=0) - p.m_p * kin.piston_com_acc.sum(axis=0))
        worst["platform_force"] = max(worst["platform_force"], np.max(np.abs(f_plat)) / scale)
        worst["platform_moment"] = max(worst["platform_moment"], np.max(np.abs(m_plat)) / scale)
        worst["robot_force"] = max(worst["robot_force"], np.max(np.abs(f_robot)) / scale)
        worst["hinge_axis_moment"] = max(worst["hinge_axis_moment"], sol.hinge_axis_moment / scale)
        worst["piston_axial"] = max(worst["piston_axial"], sol.piston_axial_mismatch / scale)
    print(f"{which}: Newton-Euler residuals relative to total weight: "
          + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))
    for name, value in worst.items():
        assert value < 1e-13, f"{which}: {name} residual {value:.3e} (relative to the total weight)"


def test_inconsistent_state_is_visible_in_the_residuals(paper_sim):
    """The residual checks can fail: a state off the constraint manifold shows at its level."""
    sim = paper_sim
    m, d = sim.model, sim.data
    q, qd, qdd = rm.paper_state(1.0)
    kin = sim.set_state(q, qd, qdd)
    qacc = np.zeros(m.nv)
    qacc[sim.dof_index] = kin.qacc
    assert max(sim.constraint_residuals(qacc)) < 1e-13
    slide1 = sim.slide_dof[0]
    bad = qacc.copy()
    bad[slide1] += 1e-6  # piston 1 accelerates, the platform does not follow
    assert sim.constraint_residuals(bad)[2] > 0.5e-6
    d.qvel[slide1] += 1e-6
    mujoco.mj_fwdPosition(m, d)
    mujoco.mj_fwdVelocity(m, d)
    assert sim.constraint_residuals(qacc)[1] > 0.5e-6
    d.qpos[m.jnt_qposadr[m.dof_jntid[slide1]]] += 1e-6
    mujoco.mj_fwdPosition(m, d)
    assert sim.constraint_residuals(qacc)[0] > 0.5e-6


def test_mujoco_matches_model_md_checkpoints(paper_sim):
    """MODEL.md section 9 (paper parameters), from tests/fixtures/checkpoints.toml."""
    with open(REPO / "tests" / "fixtures" / "checkpoints.toml", "rb") as f:
        c = tomllib.load(f)
    worst = 0.0
    for cp in c["forces"]:
        sol = paper_sim.solve(*rm.paper_state(cp["t"]))
        worst = max(worst, rm.relative_force_error([sol.force], [cp["force"]])[0])
    static = paper_sim.solve(c["static"]["q"], [0.0] * 3, [0.0] * 3)
    worst = max(worst, rm.relative_force_error([static.force], [c["static"]["force"]])[0])
    print(f"MODEL.md section 9 forces: max relative difference {worst:.3e}")
    assert worst < FORCE_RTOL

    at0 = paper_sim.solve(*rm.paper_state(0.0))
    assert np.max(np.abs(at0.leg_len - c["t0"]["leg_len"])) < 5e-9
    assert abs(at0.x - c["t0"]["x"]) < 5e-9 and abs(at0.y - c["t0"]["y"]) < 5e-9

    # M = dF/dqdd at t = 0: F is affine in qdd, so columns are F(qdd = e_j) - F(qdd = 0).
    q, qd, _ = rm.paper_state(0.0)
    f0 = paper_sim.solve(q, qd, [0.0] * 3).force
    M = np.column_stack([paper_sim.solve(q, qd, np.eye(3)[j]).force - f0 for j in range(3)])
    M_expected = np.array(c["t0"]["mass_matrix"])
    err = np.max(np.abs(M - M_expected)) / np.max(np.abs(M_expected))
    print(f"MODEL.md section 9 mass matrix: max relative difference {err:.3e}")
    assert err < FORCE_RTOL


def test_mujoco_matches_h2_fixture(h2_sim, h2_states):
    """tests/fixtures/h2_expected.csv: external wrench and tilted gravity, 40 states."""
    exp = rm.read_csv(H2_EXPECTED)
    sols = rm.solve_many(h2_sim, *h2_states)
    rel = rm.relative_force_error(forces_of(sols), np.column_stack([exp["F1"], exp["F2"], exp["F3"]]))
    kin = np.array([[*s.leg_len, s.x, s.y] for s in sols])
    kin_err = np.max(np.abs(kin - np.column_stack([exp[c] for c in ("L1", "L2", "L3", "x", "y")])))
    print(f"h2 fixture: max relative force difference {rel.max():.3e}, max |L, x, y difference| {kin_err:.3e}")
    assert rel.max() < FORCE_RTOL
    assert kin_err < KINEMATICS_ATOL


def test_wrong_piston_mass_fails_against_fixture(h2_sim, h2_states):
    """Teeth, without rpsgen: the h2 fixture rejects a MuJoCo model whose piston is 1% heavier."""
    wrong = rm.Rps3MuJoCo(h2_sim.params.replace(m_p=h2_sim.params.m_p * 1.01))
    exp = rm.read_csv(H2_EXPECTED)
    rel = rm.relative_force_error(forces_of(rm.solve_many(wrong, *h2_states)),
                                  np.column_stack([exp["F1"], exp["F2"], exp["F3"]]))
    print(f"h2 fixture, piston mass +1%: max relative force difference {rel.max():.3e}")
    assert rel.max() > 100 * FORCE_RTOL


def test_bad_parameter_file_is_reported(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER_PARAMS.read_text().replace("com_from_tip", "com_from_top"))
    with pytest.raises(rm.ParamError, match=r"bad.toml: unknown key\(s\) \['com_from_top'\] in \[piston\]"):
        rm.load_params(bad)


# --------------------------------------------------------------------------------------------
# rpsgen against MuJoCo
# --------------------------------------------------------------------------------------------


def paper_run(rpsgen, tmp_path, extra=()):
    cols = run_rpsgen(rpsgen, ["--paper", "--t-end", PAPER_T_END, "--dt", PAPER_DT, *extra], tmp_path)
    n = int(round(PAPER_T_END / PAPER_DT)) + 1
    assert len(cols["t"]) == n, f"rpsgen --paper wrote {len(cols['t'])} rows, expected {n}"
    assert np.max(np.abs(cols["t"] - PAPER_DT * np.arange(n))) < 1e-9
    return cols


def test_paper_trajectory_matches_rpsgen(rpsgen, paper_sim, tmp_path):
    cols = paper_run(rpsgen, tmp_path)
    compare_with_rpsgen("paper trajectory", rm.solve_many(paper_sim, *paper_states(cols["t"])), cols)


@pytest.mark.parametrize("which", ["paper", "h2"])
def test_random_states_match_rpsgen(which, rpsgen, paper_sim, h2_sim, tmp_path):
    sim, params = (paper_sim, PAPER_PARAMS) if which == "paper" else (h2_sim, H2_PARAMS)
    q, qd, qdd = random_states(20261213 if which == "paper" else 42, 200)
    traj = tmp_path / "random.csv"
    rm.write_trajectory_csv(traj, np.arange(len(q), dtype=float), q, qd, qdd)
    cols = run_rpsgen(rpsgen, ["--params", params, "--trajectory", traj], tmp_path)
    compare_with_rpsgen(f"random states, {which} parameters", rm.solve_many(sim, q, qd, qdd), cols)


def test_h2_states_match_rpsgen(rpsgen, h2_sim, h2_states, tmp_path):
    cols = run_rpsgen(rpsgen, ["--params", H2_PARAMS, "--trajectory", H2_STATES], tmp_path)
    compare_with_rpsgen("h2 states", rm.solve_many(h2_sim, *h2_states), cols)


def test_wrong_piston_mass_fails_against_rpsgen(rpsgen, paper_sim, tmp_path):
    """Teeth: the same comparison with a MuJoCo piston 1% heavier must fail by far."""
    cols = paper_run(rpsgen, tmp_path)
    wrong = rm.Rps3MuJoCo(paper_sim.params.replace(m_p=paper_sim.params.m_p * 1.01))
    rel = rm.relative_force_error(rpsgen_forces(cols), forces_of(rm.solve_many(wrong, *paper_states(cols["t"]))))
    print(f"paper trajectory, piston mass +1%: max relative force difference {rel.max():.3e}, "
          f"min {rel.min():.3e} (tolerance {FORCE_RTOL})")
    assert rel.max() > 100 * FORCE_RTOL
    with pytest.raises(AssertionError, match="rpsgen and MuJoCo forces differ"):
        compare_with_rpsgen("paper trajectory, piston mass +1%", rm.solve_many(wrong, *paper_states(cols["t"])), cols)


def test_committed_verification_svg_is_current(rpsgen, tmp_path):
    """docs/mujoco-verification.svg is generated: regenerate it here and compare fingerprints."""
    import verify_plot

    committed = REPO / "docs" / "mujoco-verification.svg"
    stale = f"{committed} is stale or missing: run `{verify_plot.COMMAND}` and commit"
    assert committed.is_file(), stale
    text = committed.read_text(encoding="utf-8")
    assert text.splitlines()[0] == f"<!-- {verify_plot.GENERATED_LINE} -->", stale
    assert f"<desc>Generated by `{verify_plot.COMMAND}`; do not edit.</desc>" in text, stale
    import xml.etree.ElementTree as ET
    ET.fromstring(text)  # well-formed XML: browsers and strict SVG readers show it
    fresh = tmp_path / "mujoco-verification.svg"
    if not Path(rpsgen).is_file():
        pytest.fail(f"rpsgen binary not found at {rpsgen}: build it with `cargo build --release -p rpsgen` "
                    "or set RPSGEN", pytrace=False)
    assert verify_plot.main(["--rpsgen", str(rpsgen), "--out", str(fresh)]) == 0, \
        "verify_plot: rpsgen and MuJoCo disagree beyond 1e-9"
    assert verify_plot.read_fingerprint(fresh) is not None
    assert verify_plot.read_fingerprint(committed) == verify_plot.read_fingerprint(fresh), stale


# --------------------------------------------------------------------------------------------
# Joint reactions (MODEL.md section 11)
# --------------------------------------------------------------------------------------------

#: `rpsgen solve` output groups for the reaction comparisons: the motion columns (forces,
#: compared as before) and the 27 reaction columns.
REACTION_OUTPUTS = ["--outputs", "motion,reactions"]


def reaction_scale(reactions):
    """Per state: the largest magnitude of the nine reaction vectors (the relative errors' scale)."""
    reactions = np.asarray(reactions)
    return np.max(np.linalg.norm(reactions.reshape(len(reactions), 9, 3), axis=2), axis=1)


def hinge_axis_moments(reactions):
    """n x 3: n_R,i . u_i for each leg, from a reaction array in the order of REACTION_COLUMNS."""
    n_r = np.asarray(reactions)[:, 18:27].reshape(-1, 3, 3)
    return np.einsum("kij,ij->ki", n_r, rm.HINGE_AXES)


def mujoco_reaction_checks(solutions):
    """Per state, relative to reaction_scale: MuJoCo's max |n_R . u| and the max difference of
    its two revolute-reaction methods."""
    scale = reaction_scale(rm.reactions_of(solutions))
    axis = np.array([s.hinge_axis_moment for s in solutions]) / scale
    methods = np.array([s.revolute_method_mismatch for s in solutions]) / scale
    return axis, methods


def compare_reactions_with_rpsgen(label, solutions, cols):
    """Asserts joint-reaction agreement (REACTION_RTOL) between rpsgen's 27 columns and MuJoCo,
    that both have no moment about the hinge axes, and MuJoCo's two methods agree; returns the
    max relative difference."""
    n = len(solutions)
    assert len(cols["t"]) == n, f"{label}: rpsgen wrote {len(cols['t'])} rows, expected {n}"
    try:
        theirs = rm.reactions_from_columns(cols)
    except rm.RpsgenError as e:
        pytest.fail(f"{label}: {e}", pytrace=False)
    ours = rm.reactions_of(solutions)
    scale = reaction_scale(ours)
    rel = rm.relative_reaction_error(theirs, ours)
    worst = int(np.argmax(rel))
    col = int(np.argmax(np.abs(theirs[worst] - ours[worst])))
    per_group = {g: float(np.max(np.max(np.abs(theirs - ours)[:, 9 * j:9 * j + 9], axis=1) / scale))
                 for j, g in enumerate(("f_S", "f_R", "n_R"))}
    axis_rpsgen = float(np.max(np.max(np.abs(hinge_axis_moments(theirs)), axis=1) / scale))
    axis_mujoco, methods = (float(v.max()) for v in mujoco_reaction_checks(solutions))
    print(f"{label}: {n} states, max relative reaction difference {rel.max():.3e} (row {worst}, {rm.REACTION_COLUMNS[col]}; "
          + ", ".join(f"{g} {v:.2e}" for g, v in per_group.items())
          + f"), largest reaction {scale.min():.4g}..{scale.max():.4g}; |n_R . u| / scale: "
          f"MuJoCo {axis_mujoco:.2e}, rpsgen {axis_rpsgen:.2e}; MuJoCo cfrc_int vs leg Newton-Euler {methods:.2e}")
    assert rel.max() <= REACTION_RTOL, (
        f"{label}: rpsgen and MuJoCo joint reactions differ by {rel.max():.3e} relative at row {worst}, "
        f"column {rm.REACTION_COLUMNS[col]} (rpsgen {theirs[worst, col]!r}, MuJoCo {ours[worst, col]!r}), "
        f"tolerance {REACTION_RTOL}")
    assert axis_mujoco <= MUJOCO_REACTION_CHECK, f"{label}: MuJoCo's hinge reactions have a moment about the axis"
    assert axis_rpsgen <= MUJOCO_REACTION_CHECK, f"{label}: rpsgen's n_R has a component along the hinge axis"
    assert methods <= MUJOCO_REACTION_CHECK, f"{label}: MuJoCo's two revolute-reaction methods disagree"
    return float(rel.max())


@pytest.mark.parametrize("which", ["paper", "h2", "random"])
def test_mujoco_reactions_are_consistent(which, paper_sim, h2_sim, h2_states):
    """MuJoCo alone: no moment about the hinge axes (the hinges are free, so this checks the
    solve, the efc_force sign and the moment's reference point), and the revolute reaction from
    cfrc_int equals the one from the legs' Newton-Euler equations with MuJoCo's accelerations."""
    sim = h2_sim if which == "h2" else paper_sim
    if which == "paper":
        states = paper_states(np.linspace(0.0, 20.0, 41))
    elif which == "h2":
        states = h2_states
    else:
        states = random_states(8, 40)
    sols = rm.solve_many(sim, *states)
    axis, methods = mujoco_reaction_checks(sols)
    print(f"{which}: {len(sols)} states, relative to the largest reaction: max |n_R . u| {axis.max():.2e}, "
          f"max |cfrc_int - leg Newton-Euler| {methods.max():.2e}")
    assert axis.max() <= MUJOCO_REACTION_CHECK
    assert methods.max() <= MUJOCO_REACTION_CHECK


def test_mujoco_matches_model_md_reaction_checkpoints(paper_sim):
    """MODEL.md section 11's table (tests/fixtures/checkpoints.toml, [[reactions]]): f_S (platform
    on piston), f_R and n_R (base on cylinder, about a_i); and leg 3 mirrors leg 2 in x at t = 0."""
    with open(REPO / "tests" / "fixtures" / "checkpoints.toml", "rb") as f:
        c = tomllib.load(f)
    assert len(c["reactions"]) == 5, "the fixture should hold the five rows of MODEL.md section 11's table"
    worst = 0.0
    for cp in c["reactions"]:
        sol = paper_sim.solve(*rm.paper_state(cp["t"]))
        i = cp["leg"] - 1
        ours = np.array([sol.spherical_force[i], sol.revolute_force[i], sol.revolute_moment[i]])
        table = np.array([cp["f_s"], cp["f_r"], cp["n_r"]])
        rel = np.max(np.abs(ours - table)) / np.max(np.linalg.norm(table, axis=1))
        print(f"t = {cp['t']:.6f}, leg {cp['leg']}: max relative difference {rel:.2e}")
        assert rel < REACTION_CHECKPOINT_RTOL, (
            f"t = {cp['t']}, leg {cp['leg']}: MuJoCo f_S, f_R, n_R {ours.tolist()}, MODEL.md {table.tolist()}")
        worst = max(worst, rel)
    print(f"MODEL.md section 11 reactions: max relative difference {worst:.3e} (tolerance {REACTION_CHECKPOINT_RTOL})")

    # Mirror x -> -x: forces transform with M = diag(-1, 1, 1), moments (pseudovectors) with -M.
    at0 = paper_sim.solve(*rm.paper_state(0.0))
    mirror = np.diag([-1.0, 1.0, 1.0])
    err = max(np.max(np.abs(at0.spherical_force[2] - mirror @ at0.spherical_force[1])),
              np.max(np.abs(at0.revolute_force[2] - mirror @ at0.revolute_force[1])),
              np.max(np.abs(at0.revolute_moment[2] + mirror @ at0.revolute_moment[1])))
    scale = reaction_scale(rm.reactions_of([at0]))[0]
    print(f"t = 0: leg 3 mirrors leg 2 in x to {err / scale:.2e} relative")
    assert err / scale < 1e-13


@pytest.mark.parametrize("engine", ["generated", "reference"])
def test_paper_trajectory_reactions_match_rpsgen(engine, rpsgen, paper_sim, tmp_path):
    """Both of rpsgen's engines (the generated design kernel, the reference's 12x12 solve)."""
    cols = paper_run(rpsgen, tmp_path, [*REACTION_OUTPUTS, "--engine", engine])
    sols = rm.solve_many(paper_sim, *paper_states(cols["t"]))
    compare_with_rpsgen(f"paper trajectory, {engine} engine (motion,reactions)", sols, cols)
    compare_reactions_with_rpsgen(f"paper trajectory, {engine} engine", sols, cols)


@pytest.mark.parametrize("which", ["paper", "h2"])
def test_random_states_reactions_match_rpsgen(which, rpsgen, paper_sim, h2_sim, tmp_path):
    sim, params = (paper_sim, PAPER_PARAMS) if which == "paper" else (h2_sim, H2_PARAMS)
    q, qd, qdd = random_states(20261213 if which == "paper" else 42, 200)
    traj = tmp_path / "random.csv"
    rm.write_trajectory_csv(traj, np.arange(len(q), dtype=float), q, qd, qdd)
    cols = run_rpsgen(rpsgen, ["--params", params, "--trajectory", traj, *REACTION_OUTPUTS], tmp_path)
    sols = rm.solve_many(sim, q, qd, qdd)
    compare_with_rpsgen(f"random states, {which} parameters (motion,reactions)", sols, cols)
    compare_reactions_with_rpsgen(f"random states, {which} parameters", sols, cols)


def test_h2_states_reactions_match_rpsgen(rpsgen, h2_sim, h2_states, tmp_path):
    cols = run_rpsgen(rpsgen, ["--params", H2_PARAMS, "--trajectory", H2_STATES, *REACTION_OUTPUTS], tmp_path)
    compare_reactions_with_rpsgen("h2 states", rm.solve_many(h2_sim, *h2_states), cols)


def test_wrong_model_or_convention_fails_reaction_comparison(rpsgen, paper_sim, tmp_path):
    """Teeth: a MuJoCo piston whose com is 1% further from the spherical joint fails the
    reaction comparison by far, and so do convention errors on the correct model: f_S with the
    sign of the force on the platform, n_R about b_i or about the cylinder com instead of a_i."""
    cols = paper_run(rpsgen, tmp_path, REACTION_OUTPUTS)
    states = paper_states(cols["t"])
    theirs = rm.reactions_from_columns(cols)

    wrong = rm.Rps3MuJoCo(paper_sim.params.replace(h_p=paper_sim.params.h_p * 1.01))
    wrong_sols = rm.solve_many(wrong, *states)
    rel = rm.relative_reaction_error(theirs, rm.reactions_of(wrong_sols))
    rel_f = rm.relative_force_error(rpsgen_forces(cols), forces_of(wrong_sols))
    print(f"paper trajectory, piston com offset h_p +1%: max relative reaction difference {rel.max():.3e}, "
          f"min {rel.min():.3e} (tolerance {REACTION_RTOL}); forces {rel_f.max():.3e}")
    assert rel.max() > 100 * REACTION_RTOL
    with pytest.raises(AssertionError, match="rpsgen and MuJoCo joint reactions differ"):
        compare_reactions_with_rpsgen("paper trajectory, h_p +1%", wrong_sols, cols)

    sols = rm.solve_many(paper_sim, *states)
    ours = rm.reactions_of(sols)
    assert rm.relative_reaction_error(theirs, ours).max() <= REACTION_RTOL
    p = paper_sim.params
    f_r, n_r = ours[:, 9:18].reshape(-1, 3, 3), ours[:, 18:27].reshape(-1, 3, 3)
    kins = [rm.exact_kinematics(p, *(a[k] for a in states)) for k in range(len(sols))]
    b_world = np.array([kin.P + (kin.R @ p.b.T).T for kin in kins])  # n x 3 x 3, the points b_i
    c_world = p.a + p.h_c * (b_world - p.a) / np.linalg.norm(b_world - p.a, axis=2, keepdims=True)
    variants = {
        "f_S as the force on the platform": np.hstack([-ours[:, :9], ours[:, 9:]]),
        "n_R about b_i": np.hstack([ours[:, :18], (n_r + np.cross(p.a - b_world, f_r)).reshape(-1, 9)]),
        "n_R about the cylinder com": np.hstack([ours[:, :18], (n_r + np.cross(p.a - c_world, f_r)).reshape(-1, 9)]),
    }
    for name, variant in variants.items():
        rel = rm.relative_reaction_error(theirs, variant)
        print(f"paper trajectory, {name}: max relative reaction difference {rel.max():.3e}")
        assert rel.max() > 1e-3, name
