#!/usr/bin/env python3
"""Writes the hand-made seeds of the fmu_sequence target into fuzz/corpus/fmu_sequence/.

Run from the repository root: python3 fuzz/seeds/fmu_sequence.py

The bytes follow how `arbitrary` 1.x decodes the target's `Input` (fuzz_targets/
fmu_sequence.rs): an enum variant is a little-endian u32 t with (t * count) >> 32 = index, a
bool or u8 one byte, a Vec a sequence of (1, element) ending with 0. Change this file with
the types there (variant order and count, field order).
"""
import struct
from pathlib import Path


def tag(i, n):
    t = -(-(i << 32) // n)
    assert (t * n) >> 32 == i and t < 2**32
    return struct.pack("<I", t)


def b(x):
    return bytes([x])


#: The variants of Resources, in declaration order.
NULL, MISSING, HYDRAULIC = 0, 2, 6


def inst(forward, resources=NULL, fmu_type=1):
    # Instantiate { forward, guid: Right, resources, fmu_type (1 co-simulation, 0 Model
    # Exchange), four false, spoil: 255 }
    return b(forward) + tag(0, 5) + tag(resources, 7) + b(fmu_type) + b(0) * 4 + b(255)


def op(i):
    return tag(i, 34)  # the 34 variants of Op, in declaration order


def num_base():
    return tag(0, 5)


def num_special(k):
    return tag(3, 5) + b(k)  # Num::Special(k): SPECIAL[k] in fuzz/src/lib.rs


def num_offset(k):
    return tag(2, 5) + struct.pack("<h", k)  # Num::Offset(k): base + k / 256


def vec(items):
    return b"".join(b(1) + i for i in items) + b(0)


def values(vrs, nums=()):
    return vec([tag(0, 2) + b(k) for k in vrs]) + vec(list(nums)) + b(0) + b(0)


def on(which, o):
    return b(1) + b(which) + o


def sequence(first_forward, ops, first_resources=NULL, first_type=1, second_type=1):
    return (inst(first_forward, first_resources, first_type) + inst(1 - first_forward, NULL, second_type)
            + b"".join(ops) + b(0))


DO_STEP = op(24) + num_base() + num_base()  # fmi2DoStep(current time, 1e-3 s)
# Value references (the 45 robot parameters, then the 12 workspace limits limits.*, then
# each model's own variables; see fmu/src/variables.rs).
LEG_LENGTH_MAX, Z_MIN = 46, 47  # limits.leg_length[2], limits.z[1]
FORWARD_OUTPUTS = [67, 70, 73, 84]  # z, zd, zdd, detJA of the forward FMU
FORWARD_F2, INTEGRATOR_STEP = 65, 63
INVERSE_OUTPUTS = [71, 72, 73, 82]  # F1, F2, F3, detJA of the inverse FMU
TRAJECTORY, INVERSE_Z = 57, 62
# Added after the first interface (appended: the numbers above are unchanged). Inverse FMU:
# Ldd1..3, xd, yd (83..87), traj_z .. traj_gammadd (88..96), the reactions fS1x .. nR3z
# (97..123), the wrench inputs F_ext_x .. N_ext_z (124..129), the String parameter
# motion_file (130); for a robot with a [hydraulics] table (Resources::Hydraulic) then the
# parameters hydraulics.bore_diameter .. supply_pressure (131..134) and p1 .. margin3
# (135..149). Forward FMU: the wrench inputs (85..90).
DESIGN_OUTPUTS = [83, 87, 88, 96, 97, 123]  # Ldd1, yd, traj_z, traj_gammadd, fS1x, nR3z
INVERSE_F_EXT_Z, INVERSE_N_EXT_X = 126, 127
ROD_DIAMETER, HYDRAULIC_OUTPUTS = 132, [135, 141, 146, 149]  # p1, Q1, P3, margin3
MOTION_FILE = 130
#: Op::SetString's choices (texts[i] % 5): "", "x", "lift.toml", a valid and an invalid
#: motion file by absolute path.
LIFT, OUTSIDE = 2, 4
FORWARD_F_EXT_Z = 87
GET_STATE, SET_STATE = op(16) + b(0) + b(0), op(17) + b(0)  # slot 0
TERMINATED = op(26) + b(3) + b(0) + b(3)  # fmi2GetBooleanStatus(fmi2Terminated)
DO_STEP_STATUS = op(26) + b(0) + b(0) + b(0)  # fmi2GetStatus(fmi2DoStepStatus)
LAST_TIME = op(26) + b(2) + b(0) + b(1)  # fmi2GetRealStatus(fmi2LastSuccessfulTime)


def happy_path():
    """Both models initialised and stepped; a forward FMU state saved, serialized,
    deserialized, restored and stepped again; terminate and reset."""
    f = [op(3) + num_base() + b(0) + num_base(), op(4), op(5), DO_STEP, DO_STEP, DO_STEP,
         op(8) + values(FORWARD_OUTPUTS),
         op(16) + b(0) + b(0), op(19) + b(0) + b(0),
         op(20) + b(1) + tag(0, 2) + b(0) + b(0) + b(0) + b(0),
         op(17) + b(1), DO_STEP, op(8) + values(FORWARD_OUTPUTS), op(18) + b(0) + b(0), op(6), op(7)]
    i = [op(4), op(5), DO_STEP, op(8) + values(INVERSE_OUTPUTS), DO_STEP, op(6)]
    return sequence(1, [on(0, o) for o in f[:6]] + [on(1, o) for o in i] + [on(0, o) for o in f[6:]])


def integrator_step_overflow():
    """integrator_step = 1e-300 (finite and positive, so accepted), then a 1 ms step: more
    than 2^64 RK4 sub-steps."""
    return sequence(1, [on(0, o) for o in [
        op(12) + values([INTEGRATOR_STEP], [num_special(9)]), op(4), op(5), DO_STEP]])


def time_overflow():
    """startTime = f64::MAX, then a step of f64::MAX: the FMU's time becomes infinite."""
    return sequence(0, [on(0, o) for o in [
        op(3) + num_special(5) + b(0) + num_base(), op(4), op(5),
        op(24) + num_base() + num_special(5),
        op(26) + b(2) + b(0) + b(1)]])  # fmi2GetRealStatus(fmi2LastSuccessfulTime)


def inverse_input_outside_the_workspace():
    """Inverse FMU in input mode, z set to 0.266 m (legs below limits.leg_length): fmi2GetReal
    and fmi2DoStep are discarded, fmi2Terminated is true; the saved state rolls back."""
    return sequence(0, [on(0, o) for o in [
        op(4), op(13) + values([TRAJECTORY]) + vec([struct.pack("<i", 0)]), op(5), GET_STATE,
        op(12) + values([INVERSE_Z], [num_offset(-64)]),
        op(8) + values(INVERSE_OUTPUTS), DO_STEP, TERMINATED, DO_STEP_STATUS, LAST_TIME,
        op(8) + values(INVERSE_OUTPUTS), SET_STATE, DO_STEP, op(8) + values(INVERSE_OUTPUTS)]])


def forward_discard_and_rollback():
    """Forward FMU with F2 = 1e300 N: the step is discarded (StepFailed, time kept); the
    saved state is restored and the run goes on with the holding force."""
    return sequence(1, [on(0, o) for o in [
        op(3) + num_base() + b(0) + num_base(), op(4), op(5), DO_STEP, GET_STATE,
        op(12) + values([FORWARD_F2], [num_special(10)]), DO_STEP, op(8) + values(FORWARD_OUTPUTS),
        DO_STEP_STATUS, TERMINATED, LAST_TIME, SET_STATE,
        op(12) + values([FORWARD_F2], [num_base()]), DO_STEP, op(8) + values(FORWARD_OUTPUTS)]])


def limits_and_log_categories():
    """An unknown log category (a warning) next to a known one; an infinite leg-length limit
    (refused) and an unbounded z range (accepted, read back as -INF)."""
    return sequence(1, [on(0, o) for o in [
        op(2) + b(1) + vec([b(4), b(3)]) + b(0),
        op(12) + values([LEG_LENGTH_MAX], [num_special(1)]), op(7),
        op(12) + values([Z_MIN], [num_special(2)]), op(4), op(5), op(8) + values([Z_MIN]), DO_STEP]])


def motion_files():
    """The inverse FMU (resources: a folder with lift.toml but no params.toml) follows
    lift.toml: motion_file set and read back, steps, a state saved and serialized; then a
    motion file with a waypoint outside the workspace, refused at the end of initialization,
    and motion_file set after initialization (an error)."""
    return sequence(0, [on(0, o) for o in [
        op(4), op(15) + values([MOTION_FILE]) + vec([b(LIFT)]), op(11) + values([MOTION_FILE]), op(5),
        DO_STEP, DO_STEP, op(8) + values(INVERSE_OUTPUTS + DESIGN_OUTPUTS), GET_STATE,
        op(19) + b(0) + b(0), op(20) + b(1) + tag(0, 2) + b(0) + b(0) + b(0) + b(0), op(17) + b(1),
        DO_STEP, op(11) + values([MOTION_FILE]), op(15) + values([MOTION_FILE]) + vec([b(LIFT)]),
        op(7), op(15) + values([MOTION_FILE]) + vec([b(OUTSIDE)]), op(4), op(5), op(7), op(4), op(5)]],
        first_resources=MISSING)


def directional_derivatives():
    """fmi2GetDirectionalDerivative: the inverse FMU in input mode (F1..F3 with respect to
    z, zd, zdd and F_ext_z; then a pair it does not provide, fS1x with respect to z, an
    error), the forward FMU (zdd with respect to F1 and N_ext_x; a parameter as a known, an
    error)."""
    dd = lambda unknowns, knowns, seeds: op(21) + values(unknowns) + values(knowns, seeds)
    i = [op(4), op(13) + values([TRAJECTORY]) + vec([struct.pack("<i", 0)]), op(5),
         dd(INVERSE_OUTPUTS[:3], [INVERSE_Z, INVERSE_Z + 3, INVERSE_Z + 6, INVERSE_F_EXT_Z],
            [num_base(), num_offset(100), num_base(), num_offset(-50)]),
         dd([DESIGN_OUTPUTS[4]], [INVERSE_Z], [num_base()])]
    f = [op(4), op(5), DO_STEP, dd([FORWARD_OUTPUTS[2]], [FORWARD_F2 - 1, FORWARD_F_EXT_Z + 1], [num_base(), num_base()]),
         dd([FORWARD_OUTPUTS[2]], [LEG_LENGTH_MAX], [num_base()])]
    return sequence(0, [on(0, o) for o in i] + [on(1, o) for o in f])


# Model Exchange's operations (after GetStatus = 26).
ENTER_EVENT, NEW_DISCRETE, ENTER_CONTINUOUS, COMPLETED, SET_TIME, SET_STATES, GET_VECTOR = range(27, 34)


def model_exchange():
    """Both FMUs as Model Exchange: initialization to EventMode, the event iteration, continuous
    time; the forward FMU's states set, derivatives read (inside the workspace, then z far
    outside: fmi2Discard, and terminateSimulation from fmi2CompletedIntegratorStep), a state
    saved and restored; the inverse FMU's time set and outputs read; a co-simulation call on
    a Model Exchange instance (an error)."""
    states = lambda *nums: op(SET_STATES) + b(6) + vec(list(nums)) + b(0)
    vector = lambda which, n: op(GET_VECTOR) + b(which) + b(n) + b(0)
    f = [op(4), op(5), op(NEW_DISCRETE) + b(0), op(ENTER_CONTINUOUS), vector(2, 6), vector(3, 6), vector(1, 0),
         op(SET_TIME) + num_offset(64), states(num_base(), num_offset(3), num_base(), num_offset(2)), vector(0, 6),
         op(COMPLETED) + b(0) + b(0), op(8) + values(FORWARD_OUTPUTS + [91, 96]), GET_STATE,
         states(num_offset(-60)), vector(0, 6), op(COMPLETED) + b(0) + b(0), SET_STATE, vector(0, 6),
         op(ENTER_EVENT), op(NEW_DISCRETE) + b(0), op(ENTER_CONTINUOUS), op(6), DO_STEP]
    i = [op(4), op(5), op(ENTER_CONTINUOUS), op(SET_TIME) + num_offset(400), op(8) + values(INVERSE_OUTPUTS),
         vector(0, 0), vector(0, 6), op(7)]
    return sequence(1, [on(0, o) for o in f] + [on(1, o) for o in i], first_type=0, second_type=0)


def design_outputs_and_wrench():
    """The inverse FMU of a robot with a [hydraulics] table: reactions, hydraulic outputs and
    traj_* read, the wrench inputs changed between steps; the forward FMU pushed by F_ext_z;
    then a rod wider than the bore, refused at the end of initialization."""
    i = [op(4), op(5), op(8) + values(DESIGN_OUTPUTS + HYDRAULIC_OUTPUTS),
         op(12) + values([INVERSE_F_EXT_Z, INVERSE_N_EXT_X], [num_offset(-30000), num_offset(5000)]),
         op(8) + values(INVERSE_OUTPUTS + HYDRAULIC_OUTPUTS), DO_STEP, op(8) + values(DESIGN_OUTPUTS),
         op(12) + values([INVERSE_F_EXT_Z], [num_special(10)]), op(8) + values(INVERSE_OUTPUTS),
         op(7), op(12) + values([ROD_DIAMETER], [num_offset(26)]), op(4), op(5)]
    f = [op(4), op(5), op(12) + values([FORWARD_F_EXT_Z], [num_offset(-30000)]), DO_STEP,
         op(8) + values(FORWARD_OUTPUTS)]
    return sequence(0, [on(0, o) for o in i[:7]] + [on(1, o) for o in f] + [on(0, o) for o in i[7:]],
                    first_resources=HYDRAULIC)


if __name__ == "__main__":
    out = Path("fuzz/corpus/fmu_sequence")
    out.mkdir(parents=True, exist_ok=True)
    for name, data in [("happy_path", happy_path()),
                       ("integrator_step_overflow", integrator_step_overflow()),
                       ("time_overflow", time_overflow()),
                       ("inverse_input_outside_the_workspace", inverse_input_outside_the_workspace()),
                       ("forward_discard_and_rollback", forward_discard_and_rollback()),
                       ("limits_and_log_categories", limits_and_log_categories()),
                       ("design_outputs_and_wrench", design_outputs_and_wrench()),
                       ("motion_files", motion_files()),
                       ("directional_derivatives", directional_derivatives()),
                       ("model_exchange", model_exchange())]:
        (out / name).write_bytes(data)
