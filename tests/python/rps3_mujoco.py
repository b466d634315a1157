"""The 3-RPS robot as a MuJoCo model, and an inverse-dynamics solver built on it.

This is the independent cross-check of rpsgen: nothing here calls rpsgen code or
uses its formulas beyond the closed-form position kinematics of MODEL.md section 2, which
define what the generalised coordinates q = (z, beta, gamma) mean.

How the inverse dynamics is obtained from MuJoCo
------------------------------------------------
MuJoCo only simulates trees; the three closed loops are equality `connect` constraints at
the spherical joints, and those are soft, so `mj_inverse` alone cannot give actuator forces.
Instead, for a state (q, qd, qdd):

1. The 12 degrees of freedom of the open tree (6 free-joint DOF of the platform, 3 hinges,
   3 slides) get positions, velocities and accelerations from exact kinematics
   (`exact_kinematics`: the closed form of MODEL.md sections 2-4, differentiated with
   second-order Taylor arithmetic, i.e. exact analytic derivatives, no finite differences).
2. MuJoCo's recursive Newton-Euler (`mj_rne`, with accelerations) gives the generalised
   force `tau_open = M qacc + c` the open tree needs; the external wrench, set in
   `xfrc_applied`, is mapped to generalised forces `tau_ext` by `mj_applyFT`.
3. MuJoCo's constraint Jacobian `J_c` (`efc_J` of the 9 connect rows) and the actuator map
   `B` (unit columns on the slide DOF) give the 12x12 linear system
   `[B  J_c^T] [f; lambda] = tau_open - tau_ext`, solved for the 3 actuator forces and the
   9 spherical-joint forces. Its rank, condition number and residual are reported, and so
   are the constraint residuals at position, velocity and acceleration level (via
   MuJoCo's `efc_pos`, `efc_J qvel` and `efc_J qacc + Jdot qvel` with `mj_jacDot`), which
   show that the state handed to MuJoCo is consistent.

`lambda_i` is the force (in frame A) that leg i exerts on the platform at b_i; the piston
receives `-lambda_i`, which is MODEL.md section 11's spherical-joint force
`f_S,i = -lambda_i` (force on the piston by the platform). The sign is MuJoCo's own: for a
`connect` between site1 (b_i on the platform) and site2 (the piston tip), efc_J is
J(site1) - J(site2), and `mj_rnePostConstraint` adds `+efc_force` to the external force of
body 1 and `-efc_force` to body 2.

How the revolute-joint reactions are obtained from MuJoCo
---------------------------------------------------------
The hinges are joints of the tree, so their reaction is not a constraint force MuJoCo solves
for; it is the interaction wrench between the world and the cylinder body. With the solved
`lambda` put into `efc_force` and the exact `qacc` into `qacc`, MuJoCo's own
`mj_rnePostConstraint` computes the body accelerations `cacc`, adds the connect forces (and
`xfrc_applied`) to `cfrc_ext`, and returns in `cfrc_int[cylinder_i]` the spatial force the
parent (the world) exerts on cylinder i through its hinge: (torque; force), world-oriented,
the torque about `subtree_com` of the leg's root body. This is the primary method:
`f_R,i` = its force, `n_R,i` = its torque moved to the hinge point a_i,
`n_c + (subtree_com - a_i) x f_R,i`.

Two checks come with it, both from MuJoCo's numbers only:
- `n_R,i . u_i` (u_i the hinge axis) must be ~0: it is the generalised force the open tree
  needs at the unactuated hinge minus what the connect force supplies, so it vanishes only if
  the 12x12 solve and the efc_force sign are right and the moment is taken about a point of
  the hinge axis (`hinge_axis_moment`);
- the same reactions from the Newton-Euler equations of each whole leg (cylinder + piston)
  about a_i, assembled here from MuJoCo's per-body quantities: com accelerations and angular
  velocities/accelerations from `mj_objectAcceleration` / `mj_objectVelocity` (whose linear
  part contains -g, as MuJoCo's world acceleration is -g), inertias from `ximat` and
  `body_inertia`, com positions `xipos`, and the connect force `-lambda_i` at the tip site:
  `f_R = sum_b m_b (a_b - g) - f_S`,
  `n_R = sum_b [(x_b - a) x m_b (a_b - g) + I_b alpha_b + w_b x I_b w_b] - (b - a) x f_S`
  (`revolute_method_mismatch`: the largest difference of the two methods).
rpsgen's formulas (MODEL.md section 11's wrenches and 12x12 equations) are not used.

The parameter file is the TOML (or JSON) format of MODEL.md section 8.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------

# `limits` (MODEL.md section 14) says where rpsgen accepts a state; the multibody model itself
# does not need it, so it is accepted and not read.
_TOP_KEYS = {"gravity", "platform", "cylinder", "piston", "leg", "limits"}
_PLATFORM_KEYS = {"mass", "inertia", "external_force", "external_torque"}
_CYLINDER_KEYS = {"mass", "com_from_base", "inertia_transverse", "inertia_axial"}
_PISTON_KEYS = {"mass", "com_from_tip", "inertia_transverse", "inertia_axial"}
_LEG_KEYS = {"base", "platform"}


class ParamError(ValueError):
    """A parameter file this builder cannot use; the message names file, key and value."""


@dataclass(frozen=True)
class Params:
    """The robot, in the notation of MODEL.md (all in SI units)."""

    gravity: np.ndarray  # g, in A
    m_B: float
    I_B: np.ndarray  # 3x3, about the platform com, in B
    F_W: np.ndarray  # external force, in B, at the com
    N_W: np.ndarray  # external torque, in B
    m_c: float
    h_c: float  # cylinder com, distance from the revolute joint
    It_c: float
    Ia_c: float
    m_p: float
    h_p: float  # piston com, distance from the spherical joint
    It_p: float
    Ia_p: float
    a: np.ndarray  # 3x3, row i = a_i in A
    b: np.ndarray  # 3x3, row i = b_i in B

    def replace(self, **changes) -> "Params":
        """A copy with some fields changed (used to build deliberately wrong models)."""
        fields = {k: getattr(self, k) for k in self.__dataclass_fields__}
        fields.update(changes)
        return Params(**fields)


def _table(doc, key, keys, source):
    if key not in doc or not isinstance(doc[key], dict):
        raise ParamError(f"{source}: missing table [{key}]")
    table = doc[key]
    unknown = set(table) - keys
    missing = keys - set(table)
    if unknown:
        raise ParamError(f"{source}: unknown key(s) {sorted(unknown)} in [{key}], expected {sorted(keys)}")
    if missing:
        raise ParamError(f"{source}: missing key(s) {sorted(missing)} in [{key}]")
    return table


def _number(value, where, source):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParamError(f"{source}: {where} = {value!r}, expected a finite number")
    return float(value)


def _array(value, shape, where, source):
    arr = np.asarray(value, dtype=object)
    if arr.shape != shape:
        raise ParamError(f"{source}: {where} = {value!r}, expected an array of shape {shape}")
    return np.array([_number(v, where, source) for v in arr.flat]).reshape(shape)


def params_from_dict(doc: dict, source: str = "<dict>") -> Params:
    """Builds `Params` from a parsed parameter file, with errors naming the offending key."""
    unknown = set(doc) - _TOP_KEYS
    if unknown:
        raise ParamError(f"{source}: unknown top-level key(s) {sorted(unknown)}, expected {sorted(_TOP_KEYS)}")
    if "gravity" not in doc:
        raise ParamError(f"{source}: missing key 'gravity'")
    plat = _table(doc, "platform", _PLATFORM_KEYS, source)
    cyl = _table(doc, "cylinder", _CYLINDER_KEYS, source)
    pis = _table(doc, "piston", _PISTON_KEYS, source)
    legs = doc.get("leg")
    if not isinstance(legs, list) or len(legs) != 3:
        raise ParamError(f"{source}: expected exactly three [[leg]] entries, found {0 if legs is None else len(legs)}")
    for i, leg in enumerate(legs, start=1):
        if not isinstance(leg, dict) or set(leg) != _LEG_KEYS:
            raise ParamError(f"{source}: leg {i} must have exactly the keys {sorted(_LEG_KEYS)}, found {leg!r}")
    inertia = _array(plat["inertia"], (3, 3), "platform.inertia", source)
    if not np.allclose(inertia, inertia.T, rtol=0.0, atol=0.0):
        raise ParamError(f"{source}: platform.inertia = {inertia.tolist()} is not symmetric")
    p = Params(
        gravity=_array(doc["gravity"], (3,), "gravity", source),
        m_B=_number(plat["mass"], "platform.mass", source),
        I_B=inertia,
        F_W=_array(plat["external_force"], (3,), "platform.external_force", source),
        N_W=_array(plat["external_torque"], (3,), "platform.external_torque", source),
        m_c=_number(cyl["mass"], "cylinder.mass", source),
        h_c=_number(cyl["com_from_base"], "cylinder.com_from_base", source),
        It_c=_number(cyl["inertia_transverse"], "cylinder.inertia_transverse", source),
        Ia_c=_number(cyl["inertia_axial"], "cylinder.inertia_axial", source),
        m_p=_number(pis["mass"], "piston.mass", source),
        h_p=_number(pis["com_from_tip"], "piston.com_from_tip", source),
        It_p=_number(pis["inertia_transverse"], "piston.inertia_transverse", source),
        Ia_p=_number(pis["inertia_axial"], "piston.inertia_axial", source),
        a=np.array([_array(leg["base"], (3,), f"leg[{i}].base", source) for i, leg in enumerate(legs, 1)]),
        b=np.array([_array(leg["platform"], (3,), f"leg[{i}].platform", source) for i, leg in enumerate(legs, 1)]),
    )
    # The closed form of MODEL.md section 1 needs these equalities (they force alpha = 0).
    for what, u, v in (("leg[2].base[y] = leg[3].base[y]", p.a[1, 1], p.a[2, 1]),
                       ("leg[2].platform[y] = leg[3].platform[y]", p.b[1, 1], p.b[2, 1]),
                       ("leg[2].platform[z] = leg[3].platform[z]", p.b[1, 2], p.b[2, 2])):
        if u != v:
            raise ParamError(f"{source}: geometry requires {what}, found {u} and {v}")
    return p


def load_params(path) -> Params:
    """Reads a parameter file (TOML, or JSON if the name ends in .json)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise ParamError(f"{path}: cannot read parameter file: {e}") from e
    try:
        doc = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as e:
        raise ParamError(f"{path}: not a valid parameter file: {e}") from e
    return params_from_dict(doc, str(path))


# --------------------------------------------------------------------------------------------
# Exact kinematics: second-order Taylor arithmetic ("jets")
# --------------------------------------------------------------------------------------------


class Jet:
    """A scalar function of time with its first two derivatives, (f, f', f'').

    Arithmetic on jets is the chain and product rule applied exactly, so evaluating the
    closed-form kinematics on jets yields exact analytic velocities and accelerations.
    """

    __slots__ = ("v", "d", "dd")

    def __init__(self, v, d=0.0, dd=0.0):
        self.v, self.d, self.dd = float(v), float(d), float(dd)

    @staticmethod
    def lift(x):
        return x if isinstance(x, Jet) else Jet(x)

    def __add__(self, o):
        o = Jet.lift(o)
        return Jet(self.v + o.v, self.d + o.d, self.dd + o.dd)

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.v, -self.d, -self.dd)

    def __sub__(self, o):
        return self + (-Jet.lift(o))

    def __rsub__(self, o):
        return Jet.lift(o) - self

    def __mul__(self, o):
        o = Jet.lift(o)
        return Jet(self.v * o.v, self.d * o.v + self.v * o.d, self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd)

    __rmul__ = __mul__

    def reciprocal(self):
        r = 1.0 / self.v
        return Jet(r, -self.d * r * r, (2.0 * self.d * self.d * r - self.dd) * r * r)

    def __truediv__(self, o):
        return self * Jet.lift(o).reciprocal()

    def __rtruediv__(self, o):
        return Jet.lift(o) * self.reciprocal()


def jsin(x: Jet) -> Jet:
    s, c = math.sin(x.v), math.cos(x.v)
    return Jet(s, c * x.d, c * x.dd - s * x.d * x.d)


def jcos(x: Jet) -> Jet:
    s, c = math.sin(x.v), math.cos(x.v)
    return Jet(c, -s * x.d, -s * x.dd - c * x.d * x.d)


def jsqrt(x: Jet) -> Jet:
    r = math.sqrt(x.v)
    d = x.d / (2.0 * r)
    return Jet(r, d, (x.dd - 2.0 * d * d) / (2.0 * r))


def jatan2(y: Jet, x: Jet) -> Jet:
    """atan2 with d/dt = (x y' - y x') / (x^2 + y^2), differentiated once more."""
    r2 = x.v * x.v + y.v * y.v
    num = x.v * y.d - y.v * x.d
    num_d = x.v * y.dd - y.v * x.dd
    r2_d = 2.0 * (x.v * x.d + y.v * y.d)
    return Jet(math.atan2(y.v, x.v), num / r2, (num_d * r2 - num * r2_d) / (r2 * r2))


def _vals(js, attr):
    return np.array([getattr(j, attr) for j in js])


@dataclass
class Kinematics:
    """Everything MuJoCo needs to be put into a state consistent with (q, qd, qdd)."""

    qpos: np.ndarray  # 13: P (3), quaternion (w, x, y, z) (4), hinge angles (3), slides (3)
    qvel: np.ndarray  # 12: V_B (world), w_B (body frame), hinge rates, slide rates
    qacc: np.ndarray  # 12: time derivative of qvel
    R: np.ndarray  # platform orientation, B to A
    P: np.ndarray  # platform com position in A: (x, y, z)
    P_dot: np.ndarray  # its velocity V_B
    leg_len: np.ndarray  # l_i
    leg_rate: np.ndarray  # ld_i
    leg_acc: np.ndarray  # ldd_i
    cylinder_com_acc: np.ndarray  # 3x3, row i = a_ci (d^2/dt^2 of a_i + h_c s_i)
    piston_com_acc: np.ndarray  # 3x3, row i = a_pi (d^2/dt^2 of a_i + (l_i - h_p) s_i)


#: Revolute axes (MODEL.md section 1): leg 1 about global X, legs 2 and 3 about global Y.
HINGE_AXES = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])


def exact_kinematics(p: Params, q, qd, qdd) -> Kinematics:
    """The closed form of MODEL.md section 2 on jets: exact positions, rates, accelerations.

    Leg bodies are built with their local z axis along global z at hinge angle 0, so the
    hinge angle is the rotation about the hinge axis that turns z onto s_i:
    leg 1 (axis X): s = (0, -sin t, cos t); legs 2, 3 (axis Y): s = (sin t, 0, cos t).
    The slide displacement is the leg length l_i (the piston body origin is the spherical joint).
    """
    z, beta, gamma = (Jet(q[k], qd[k], qdd[k]) for k in range(3))
    cb, sb, cg, sg = jcos(beta), jsin(beta), jcos(gamma), jsin(gamma)
    R = [[cb, sb * sg, sb * cg],
         [Jet(0.0), cg, -1.0 * sg],
         [-1.0 * sb, cb * sg, cb * cg]]
    a, b = p.a, p.b

    def rot(v):
        return [R[r][0] * v[0] + R[r][1] * v[1] + R[r][2] * v[2] for r in range(3)]

    r1 = rot(b[0])
    r2 = rot(b[1])
    x = a[0, 0] - r1[0]
    y = a[1, 1] - r2[1]
    P = [x, y, z]

    hinge, slide, acc_c, acc_p = [], [], [], []
    for i in range(3):
        r = rot(b[i])
        L = [P[k] + r[k] - a[i, k] for k in range(3)]
        l = jsqrt(L[0] * L[0] + L[1] * L[1] + L[2] * L[2])
        theta = jatan2(-1.0 * L[1], L[2]) if i == 0 else jatan2(L[0], L[2])
        hinge.append(theta)
        slide.append(l)
        sdir = [L[k] / l for k in range(3)]
        acc_c.append([(p.h_c * sdir[k]).dd for k in range(3)])
        acc_p.append([((l - p.h_p) * sdir[k]).dd for k in range(3)])

    half_b, half_g = 0.5 * beta.v, 0.5 * gamma.v
    quat = np.array([math.cos(half_b) * math.cos(half_g), math.cos(half_b) * math.sin(half_g),
                     math.sin(half_b) * math.cos(half_g), -math.sin(half_b) * math.sin(half_g)])
    # Angular velocity in the platform frame for R = Ry(beta) Rx(gamma):
    # w_local = Rx^T (0, bd, 0) + (gd, 0, 0), and its exact time derivative.
    bd, gd, bdd, gdd = qd[1], qd[2], qdd[1], qdd[2]
    c, s = math.cos(gamma.v), math.sin(gamma.v)
    w_local = np.array([gd, c * bd, -s * bd])
    w_local_dot = np.array([gdd, -s * gd * bd + c * bdd, -c * gd * bd - s * bdd])

    qpos = np.concatenate([_vals(P, "v"), quat, _vals(hinge, "v"), _vals(slide, "v")])
    qvel = np.concatenate([_vals(P, "d"), w_local, _vals(hinge, "d"), _vals(slide, "d")])
    qacc = np.concatenate([_vals(P, "dd"), w_local_dot, _vals(hinge, "dd"), _vals(slide, "dd")])
    Rv = np.array([[e.v for e in row] for row in R])
    return Kinematics(qpos=qpos, qvel=qvel, qacc=qacc, R=Rv, P=_vals(P, "v"), P_dot=_vals(P, "d"),
                      leg_len=_vals(slide, "v"), leg_rate=_vals(slide, "d"), leg_acc=_vals(slide, "dd"),
                      cylinder_com_acc=np.array(acc_c), piston_com_acc=np.array(acc_p))


def paper_state(t: float):
    """The paper trajectory (Table 3): z = 0.516, beta = 0.03 sin t, gamma = 0.03 cos t."""
    s, c = math.sin(t), math.cos(t)
    return (np.array([0.516, 0.03 * s, 0.03 * c]),
            np.array([0.0, 0.03 * c, -0.03 * s]),
            np.array([0.0, -0.03 * s, -0.03 * c]))


# --------------------------------------------------------------------------------------------
# The MuJoCo model
# --------------------------------------------------------------------------------------------


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in np.atleast_1d(v))


def build_mjcf(p: Params) -> str:
    """The MJCF text of the 3-RPS: a free platform and three hinge-slide leg trees from the
    world, closed by site-to-site `connect` equalities at the spherical joints."""
    I = p.I_B
    legs = []
    for i in range(3):
        n = i + 1
        legs.append(f"""
    <body name="cylinder{n}" pos="{_fmt(p.a[i])}">
      <joint name="revolute{n}" type="hinge" axis="{_fmt(HINGE_AXES[i])}"/>
      <inertial pos="0 0 {p.h_c!r}" mass="{p.m_c!r}" diaginertia="{_fmt([p.It_c, p.It_c, p.Ia_c])}"/>
      <body name="piston{n}">
        <joint name="prismatic{n}" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 {-p.h_p!r}" mass="{p.m_p!r}" diaginertia="{_fmt([p.It_p, p.It_p, p.Ia_p])}"/>
        <site name="tip{n}"/>
      </body>
    </body>""")
    sites = "".join(f'\n      <site name="b{i + 1}" pos="{_fmt(p.b[i])}"/>' for i in range(3))
    connects = "".join(f'\n    <connect name="spherical{i + 1}" site1="b{i + 1}" site2="tip{i + 1}"/>' for i in range(3))
    return f"""<mujoco model="rps3">
  <compiler angle="radian" inertiafromgeom="false" balanceinertia="false"/>
  <option gravity="{_fmt(p.gravity)}" integrator="Euler" jacobian="dense">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="platform">
      <freejoint name="platform"/>
      <inertial pos="0 0 0" mass="{p.m_B!r}"
                fullinertia="{_fmt([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])}"/>{sites}
    </body>{"".join(legs)}
  </worldbody>
  <equality>{connects}
  </equality>
</mujoco>
"""


@dataclass
class Solution:
    """The result of one inverse-dynamics solve on the MuJoCo model."""

    force: np.ndarray  # F_i, actuator force on the piston along s_i (positive extends)
    joint_force: np.ndarray  # 3x3: row i = force of leg i on the platform at b_i, in A (lambda_i)
    spherical_force: np.ndarray  # 3x3: row i = f_S,i = -lambda_i, force of the platform on piston i
    revolute_force: np.ndarray  # 3x3: row i = f_R,i, force of the base on cylinder i at a_i, in A
    revolute_moment: np.ndarray  # 3x3: row i = n_R,i, its moment about a_i, in A (zero along the hinge axis)
    leg_len: np.ndarray
    leg_rate: np.ndarray
    leg_acc: np.ndarray
    x: float
    y: float
    xd: float
    yd: float
    solve_residual: float  # ||A u - rhs|| / ||rhs|| of the 12x12 solve
    rank: int  # numerical rank of A (12 expected)
    cond: float  # 2-norm condition number of A
    pos_residual: float  # max |efc_pos| (m): spherical joints closed
    vel_residual: float  # max |J qvel| (m/s)
    acc_residual: float  # max |J qacc + Jdot qvel| (m/s^2)
    jacobian_mismatch: float  # max |efc_J - (J_site1 - J_site2)|: what efc_J means
    rne_mismatch: float  # max |mj_rne - (M qacc + qfrc_bias)| / max |tau_open|
    hinge_axis_moment: float  # max |revolute moment . hinge axis| (N m): the hinges are free
    revolute_method_mismatch: float  # max |cfrc_int reaction - leg Newton-Euler reaction| (N, N m)
    piston_axial_mismatch: float  # max |(slide-joint force on piston) . s_i - F_i| (N)


class Rps3MuJoCo:
    """A MuJoCo model of one parameter set, with the 12x12 inverse-dynamics solve."""

    def __init__(self, params: Params):
        self.params = params
        self.xml = build_mjcf(params)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        if m.nv != 12 or m.nq != 13 or m.neq != 3:
            raise RuntimeError(f"unexpected MuJoCo model size nq={m.nq} nv={m.nv} neq={m.neq}")
        self.platform = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "platform")
        # MuJoCo numbers the DOF depth-first through the tree (hinge 1, slide 1, hinge 2, ...);
        # map the layout of `Kinematics` (free joint, 3 hinges, 3 slides) onto it.
        joints = ["platform"] + [f"revolute{n}" for n in (1, 2, 3)] + [f"prismatic{n}" for n in (1, 2, 3)]
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) for name in joints]
        self.qpos_index = np.concatenate([np.arange(7) + m.jnt_qposadr[ids[0]], m.jnt_qposadr[ids[1:]]])
        self.dof_index = np.concatenate([np.arange(6) + m.jnt_dofadr[ids[0]], m.jnt_dofadr[ids[1:]]])
        self.slide_dof = m.jnt_dofadr[ids[4:]]
        self.sites = [(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"b{n}"),
                       mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"tip{n}")) for n in (1, 2, 3)]
        self.cylinder_body = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"cylinder{n}") for n in (1, 2, 3)]
        self.piston_body = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"piston{n}") for n in (1, 2, 3)]
        self.B = np.zeros((12, 3))
        self.B[self.slide_dof, [0, 1, 2]] = 1.0

    @classmethod
    def from_file(cls, path) -> "Rps3MuJoCo":
        return cls(load_params(path))

    def set_state(self, q, qd, qdd) -> Kinematics:
        """Puts MuJoCo into the exact state (qpos, qvel) of (q, qd, qdd) and computes the
        position- and velocity-dependent quantities; returns the kinematics (with qacc)."""
        k = exact_kinematics(self.params, q, qd, qdd)
        m, d = self.model, self.data
        d.qpos[self.qpos_index] = k.qpos
        d.qvel[self.dof_index] = k.qvel
        d.qacc[:] = 0.0
        d.xfrc_applied[:] = 0.0
        d.xfrc_applied[self.platform, :3] = k.R @ self.params.F_W
        d.xfrc_applied[self.platform, 3:] = k.R @ self.params.N_W
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        return k

    def constraint_jacobians(self):
        """For the current state: MuJoCo's constraint Jacobian of the three connects (the 9
        equality rows of efc_J), the same from mj_jacSite (J(b_i) - J(tip_i), to pin down what
        efc_J means), Jdot qvel from mj_jacDot, and the efc row indices."""
        m, d = self.model, self.data
        eq_rows = np.flatnonzero(d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        if d.nefc != 9 or eq_rows.size != 9:
            raise RuntimeError(f"expected 9 equality constraint rows, MuJoCo has nefc={d.nefc}")
        J = d.efc_J.reshape(d.nefc, m.nv)[eq_rows]  # dense: the model sets jacobian="dense"
        J_sites = np.zeros((9, m.nv))
        Jdot_qvel = np.zeros(9)
        for i, (s1, s2) in enumerate(self.sites):
            rows = slice(3 * i, 3 * i + 3)
            j1, j2 = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jacSite(m, d, j1, None, s1)
            mujoco.mj_jacSite(m, d, j2, None, s2)
            J_sites[rows] = j1 - j2
            jd1, jd2 = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jacDot(m, d, jd1, None, d.site_xpos[s1].copy(), m.site_bodyid[s1])
            mujoco.mj_jacDot(m, d, jd2, None, d.site_xpos[s2].copy(), m.site_bodyid[s2])
            Jdot_qvel[rows] = (jd1 - jd2) @ d.qvel
        return J, J_sites, Jdot_qvel, eq_rows

    def constraint_residuals(self, qacc):
        """Max violation of the spherical joints for the current (qpos, qvel) and `qacc`
        (MuJoCo DOF order): position |efc_pos| (m), velocity |J qvel| (m/s), acceleration
        |J qacc + Jdot qvel| (m/s^2)."""
        J, _, Jdot_qvel, eq_rows = self.constraint_jacobians()
        d = self.data
        return (float(np.max(np.abs(d.efc_pos[eq_rows]))), float(np.max(np.abs(J @ d.qvel))),
                float(np.max(np.abs(J @ qacc + Jdot_qvel))))

    def solve(self, q, qd, qdd) -> Solution:
        m, d = self.model, self.data
        k = self.set_state(q, qd, qdd)
        qacc = np.zeros(m.nv)
        qacc[self.dof_index] = k.qacc

        # Open-tree inverse dynamics: M qacc + c (Coriolis, centrifugal, gravity).
        d.qacc[:] = qacc
        tau_open = np.zeros(m.nv)
        mujoco.mj_rne(m, d, 1, tau_open)
        m_qacc = np.zeros(m.nv)
        mujoco.mj_mulM(m, d, m_qacc, qacc)
        rne_mismatch = np.max(np.abs(tau_open - (m_qacc + d.qfrc_bias))) / np.max(np.abs(tau_open))

        # The external wrench, as set in xfrc_applied (world frame, at the platform com).
        tau_ext = np.zeros(m.nv)
        mujoco.mj_applyFT(m, d, d.xfrc_applied[self.platform, :3].copy(), d.xfrc_applied[self.platform, 3:].copy(),
                          d.xipos[self.platform].copy(), self.platform, tau_ext)

        J, J_sites, Jdot_qvel, eq_rows = self.constraint_jacobians()
        pos_residual, vel_residual, acc_residual = self.constraint_residuals(qacc)

        # tau_open = tau_ext + B f + J^T lambda.
        A = np.hstack([self.B, J.T])
        rhs = tau_open - tau_ext
        u = np.linalg.solve(A, rhs)
        sv = np.linalg.svd(A, compute_uv=False)
        rank = int(np.sum(sv > sv[0] * A.shape[0] * np.finfo(float).eps))
        residual = np.linalg.norm(A @ u - rhs) / np.linalg.norm(rhs)
        return Solution(
            force=u[:3].copy(), joint_force=u[3:].reshape(3, 3).copy(), spherical_force=-u[3:].reshape(3, 3),
            leg_len=k.leg_len, leg_rate=k.leg_rate, leg_acc=k.leg_acc,
            x=float(k.P[0]), y=float(k.P[1]), xd=float(k.P_dot[0]), yd=float(k.P_dot[1]),
            solve_residual=float(residual), rank=rank, cond=float(sv[0] / sv[-1]),
            pos_residual=float(pos_residual), vel_residual=float(vel_residual), acc_residual=float(acc_residual),
            jacobian_mismatch=float(np.max(np.abs(J - J_sites))), rne_mismatch=float(rne_mismatch),
            **self._joint_reactions(qacc, eq_rows, u[3:], u[:3]))

    def _joint_reactions(self, qacc, eq_rows, lam, force) -> dict:
        """Revolute reactions from MuJoCo's cfrc_int, given the solved constraint forces
        (primary), and again from the Newton-Euler equations of each leg with MuJoCo's body
        accelerations (the check `revolute_method_mismatch`); see the module docstring.

        cfrc_int[b] is the spatial force (torque; force) the parent exerts on body b through
        its joint, in world orientation, with the torque taken about subtree_com of the root."""
        m, d = self.model, self.data
        d.qacc[:] = qacc
        d.efc_force[:] = 0.0
        d.efc_force[eq_rows] = lam
        mujoco.mj_rnePostConstraint(m, d)
        rev_f, rev_m = np.zeros((3, 3)), np.zeros((3, 3))
        axial_mismatch, axis_moment, method_mismatch = 0.0, 0.0, 0.0
        acc, vel = np.zeros(6), np.zeros(6)
        for i in range(3):
            cyl, pis = self.cylinder_body[i], self.piston_body[i]
            a_i = self.params.a[i]
            centre = d.subtree_com[m.body_rootid[cyl]]
            rev_f[i] = d.cfrc_int[cyl, 3:]
            rev_m[i] = d.cfrc_int[cyl, :3] + np.cross(centre - a_i, rev_f[i])
            axis_moment = max(axis_moment, abs(rev_m[i] @ HINGE_AXES[i]))
            s = d.xmat[pis].reshape(3, 3)[:, 2]  # the slide axis, local z of the piston
            axial_mismatch = max(axial_mismatch, abs(d.cfrc_int[pis, 3:] @ s - force[i]))

            # The same from Newton-Euler of the whole leg about a_i (fixed), MuJoCo's numbers.
            f_on_tip = -lam[3 * i:3 * i + 3]  # the connect force on body 2, the piston
            tip = d.site_xpos[self.sites[i][1]]
            ne_f = -f_on_tip
            ne_m = -np.cross(tip - a_i, f_on_tip)
            for body in (cyl, pis):
                mujoco.mj_objectAcceleration(m, d, mujoco.mjtObj.mjOBJ_BODY, body, acc, 0)
                mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
                rot = d.ximat[body].reshape(3, 3)
                inertia = rot @ np.diag(m.body_inertia[body]) @ rot.T
                w, alpha, lin = vel[:3], acc[:3], m.body_mass[body] * acc[3:]  # acc[3:] = a_b - g
                ne_f = ne_f + lin
                ne_m = ne_m + np.cross(d.xipos[body] - a_i, lin) + inertia @ alpha + np.cross(w, inertia @ w)
            method_mismatch = max(method_mismatch, float(np.max(np.abs(ne_f - rev_f[i]))),
                                  float(np.max(np.abs(ne_m - rev_m[i]))))
        return dict(revolute_force=rev_f, revolute_moment=rev_m,
                    hinge_axis_moment=float(axis_moment), piston_axial_mismatch=float(axial_mismatch),
                    revolute_method_mismatch=float(method_mismatch))


# --------------------------------------------------------------------------------------------
# Talking to `rpsgen solve` (the comparisons of test_mujoco.py and verify_plot.py)
# --------------------------------------------------------------------------------------------

STATE_COLUMNS = ("z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd")


class RpsgenError(RuntimeError):
    """`rpsgen solve` is missing, failed, or wrote output this module cannot read."""


def default_rpsgen() -> Path:
    """The binary under test: $RPSGEN, else target/release/rpsgen of this repository."""
    import os
    env = os.environ.get("RPSGEN")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2] / "target" / "release" / "rpsgen"


def read_csv(path) -> dict:
    """A numeric CSV file as {column name: float array}."""
    import csv
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise RpsgenError(f"{path}: empty CSV file")
    header, body = rows[0], [r for r in rows[1:] if r]
    try:
        data = np.array([[float(v) for v in r] for r in body], dtype=float).reshape(len(body), len(header))
    except ValueError as e:
        raise RpsgenError(f"{path}: not a numeric CSV with {len(header)} columns: {e}") from e
    return {name: data[:, j] for j, name in enumerate(header)}


def write_trajectory_csv(path, t, q, qd, qdd) -> None:
    """The trajectory format of `rpsgen solve --trajectory`, with round-trip float precision."""
    with open(path, "w", encoding="utf-8") as f:
        f.write("t," + ",".join(STATE_COLUMNS) + "\n")
        for k in range(len(t)):
            vals = [t[k], *q[k], *qd[k], *qdd[k]]
            f.write(",".join(repr(float(v)) for v in vals) + "\n")


def states_from_columns(cols: dict):
    """(q, qd, qdd) arrays (n x 3 each) from a trajectory CSV read by `read_csv`."""
    missing = [c for c in STATE_COLUMNS if c not in cols]
    if missing:
        raise RpsgenError(f"trajectory CSV lacks column(s) {missing}")
    s = np.column_stack([cols[c] for c in STATE_COLUMNS])
    return s[:, 0:3], s[:, 3:6], s[:, 6:9]


def run_rpsgen_solve(rpsgen, args, workdir) -> dict:
    """Runs `rpsgen solve ARGS --output FILE` and returns the output columns."""
    import subprocess
    rpsgen = Path(rpsgen)
    if not rpsgen.is_file():
        raise RpsgenError(f"rpsgen binary not found at {rpsgen}: build it with "
                          "`cargo build --release -p rpsgen`, or set RPSGEN to its path")
    out = Path(workdir) / "rpsgen_out.csv"
    cmd = [str(rpsgen), "solve", *map(str, args), "--output", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        raise RpsgenError(f"`{' '.join(cmd)}` failed with exit code {proc.returncode}:\n{proc.stderr}")
    cols = read_csv(out)
    missing = [c for c in ("t", "F1", "F2", "F3", "L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y") if c not in cols]
    if missing:
        raise RpsgenError(f"`{' '.join(cmd)}` output lacks column(s) {missing}; header: {list(cols)}")
    return cols


def solve_many(sim: Rps3MuJoCo, q, qd, qdd):
    """MuJoCo solutions for n states (rows of q, qd, qdd)."""
    return [sim.solve(q[k], qd[k], qdd[k]) for k in range(len(q))]


def relative_force_error(forces_a, forces_b) -> np.ndarray:
    """Per state: max_i |F_a,i - F_b,i| / max_i |F_b,i| (the force vector's relative error)."""
    forces_a, forces_b = np.asarray(forces_a), np.asarray(forces_b)
    return np.max(np.abs(forces_a - forces_b), axis=1) / np.max(np.abs(forces_b), axis=1)


#: The joint-reaction columns of `rpsgen solve --outputs reactions` (MODEL.md section 11),
#: in N and N m, frame A: f_S,1..3, f_R,1..3, n_R,1..3 (moments about a_i), x, y, z each.
REACTION_COLUMNS = tuple(f"{name}{i}{axis}" for name in ("fS", "fR", "nR") for i in (1, 2, 3) for axis in "xyz")


def reactions_of(solutions) -> np.ndarray:
    """n x 27: per solution, f_S (platform on piston), f_R, n_R (base on cylinder, about a_i),
    in the order of REACTION_COLUMNS."""
    return np.array([np.concatenate([s.spherical_force.ravel(), s.revolute_force.ravel(), s.revolute_moment.ravel()])
                     for s in solutions])


def reactions_from_columns(cols: dict) -> np.ndarray:
    """n x 27 from an rpsgen CSV read by `read_csv`, in the order of REACTION_COLUMNS."""
    missing = [c for c in REACTION_COLUMNS if c not in cols]
    if missing:
        raise RpsgenError(f"rpsgen output lacks reaction column(s) {missing}; header: {list(cols)}")
    return np.column_stack([cols[c] for c in REACTION_COLUMNS])


def relative_reaction_error(reactions_a, reactions_b) -> np.ndarray:
    """Per state (row of 27): max |a - b| over the 27 components, divided by the largest
    magnitude |v| of the nine reaction vectors of b (forces in N and moments in N m alike)."""
    a, b = np.asarray(reactions_a, dtype=float), np.asarray(reactions_b, dtype=float)
    scale = np.max(np.linalg.norm(b.reshape(len(b), 9, 3), axis=2), axis=1)
    return np.max(np.abs(a - b), axis=1) / scale
