"""The FMUs of issue 5 imported with FMPy, against the reference solver.

- fmpy.validation.validate_fmu finds no problem in either FMU;
- the inverse FMU with its defaults reproduces tests/golden/paper_trajectory.csv (the
  reference solver on the paper trajectory, 0..20 s by 0.01 s) to 1e-9 relative;
- input mode (trajectory = 0) driven by a CSV input file, with the paper parameters and,
  through `start_values`, with params/h2.toml, against the reference's random states
  (tests/golden/random_paper.csv, random_h2.csv) and against `rpsgen solve --params h2`;
- closing the loop: the forward FMU driven by the reference forces of the golden file
  recovers the paper trajectory over 5 s;
- the workspace limits (MODEL.md section 14): the limits are parameters (unbounded ranges
  as -INF / INF, accepted by validate_fmu), the forward FMU's default experiment stays at rest
  at the home pose, and under simulate_fmu a state outside the limits is refused with
  fmi2Discard naming the limit (a forward run or a built-in trajectory ends at the last valid
  communication point; input mode raises).

Run: `.venv/bin/python -m pytest tests/python/test_fmu.py -rP` (-rP prints the measured numbers).
"""

import csv
import math
import re
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.util import read_csv
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden"
H2 = REPO / "params" / "h2.toml"

INVERSE_OUTPUTS = ["F1", "F2", "F3", "L1", "L2", "L3", "Ld1", "Ld2", "Ld3", "x", "y", "detJA"]
STATE_NAMES = ["z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"]
#: The external-wrench inputs of both FMUs (frame B) and the parameters they are added to.
WRENCH = ["F_ext_x", "F_ext_y", "F_ext_z", "N_ext_x", "N_ext_y", "N_ext_z"]
WRENCH_PARAMS = [f"platform.external_{w}[{k}]" for w in ("force", "torque") for k in (1, 2, 3)]

#: Agreement of the inverse FMU with the reference solver: relative to the value, with the
#: column's largest magnitude as the floor (leg rates and x cross zero on the trajectory).
RTOL = 1e-9

#: Closed loop. The platform driven by prescribed forces (no feedback) is unstable: any
#: deviation grows by a factor of about 20 per second (measured: 2.6e-12 after 1 s, 3.9e-7
#: after 5 s), so the recovered trajectory over 5 s is only as good as the force signal.
#: The reference forces therefore come from `rpsgen solve --paper --dt 0.001` with first
#: and second input derivatives (the parabola through three neighbouring samples, as a
#: master with a tabulated signal would pass them). Tolerance on (z, beta, gamma), m and
#: rad, over 5 s; measured 3.9e-7 with the reference kernels inside the FMU.
CLOSED_LOOP_TOL = 1e-4
#: The same for (zd, betad, gammad), m/s and rad/s: the unstable mode grows in the rates
#: too (measured 1.1e-6).
CLOSED_LOOP_RATE_TOL = 1e-4
CLOSED_LOOP_DT = 0.001
#: FMPy's own master holds the inputs over each step (zero-order hold: an error of half a
#: step in the force timing), so over 1 s it stays within this bound (measured 6.7e-5).
#: (Its set_input_derivatives=True cannot be used here: FMPy 0.3.32 allocates the
#: derivative buffer for exactly 9 continuous inputs, and this FMU has 3.)
CLOSED_LOOP_ZOH_T_END = 1.0
CLOSED_LOOP_ZOH_TOL = 2e-4
CLOSED_LOOP_T_END = 5.0

#: The forward FMU's start values that put it on the paper trajectory at t = 0 (its default
#: start is the home pose at rest).
PAPER_START = {"z_start": 0.516, "beta_start": 0.0, "gamma_start": 0.03,
               "zd_start": 0.0, "betad_start": 0.03, "gammad_start": 0.0}

LIMIT_NAMES = ["limits.leg_length[1]", "limits.leg_length[2]", "limits.z[1]", "limits.z[2]",
               "limits.beta[1]", "limits.beta[2]", "limits.gamma[1]", "limits.gamma[2]",
               "limits.home[1]", "limits.home[2]", "limits.home[3]", "limits.det_ja_ratio"]


def load_csv(path: Path) -> dict:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def assert_matches(result, reference: dict, names, rows_res, rows_ref, what: str) -> float:
    """Asserts agreement to RTOL; returns the largest relative difference found."""
    worst = 0.0
    for name in names:
        got = np.asarray(result[name])[rows_res]
        want = np.asarray(reference[name])[rows_ref]
        scale = np.maximum(np.abs(want), np.max(np.abs(want)))
        rel = np.abs(got - want) / scale
        k = int(np.argmax(rel))
        assert rel[k] <= RTOL, f"{what}: {name} row {k}: FMU {got[k]!r} vs reference {want[k]!r} (rel {rel[k]:.3e})"
        worst = max(worst, float(rel[k]))
    return worst


def param_value(params: dict, name: str) -> float:
    """The value of an FMU parameter name (a key path, e.g. leg[2].platform[1]) in a TOML tree."""
    node = params
    for part in name.split("."):
        m = re.fullmatch(r"(\w+)(?:\[([\d,]+)\])?", part)
        assert m, f"unexpected parameter name {name!r}"
        node = node[m.group(1)]
        for i in (m.group(2) or "").split(",") if m.group(2) else []:
            node = node[int(i) - 1]
    return float(node)


def model_parameter_names(fmu: Path) -> list:
    md = read_model_description(fmu)
    own = {"trajectory", "integrator_step", "motion_file"}
    return [v.name for v in md.modelVariables if v.causality == "parameter" and v.name not in own
            and not v.name.startswith(("paper.", "limits.", "hydraulics.")) and not v.name.endswith("_start")]


def start_values_from(toml_path: Path, fmu: Path) -> dict:
    with open(toml_path, "rb") as f:
        tree = tomllib.load(f)
    names = model_parameter_names(fmu)
    assert len(names) == 45, names
    return {n: param_value(tree, n) for n in names}


def resolved_limits(toml_path: Path, rpsgen: Path, tmp_path: Path) -> dict:
    """The FMU parameters limits.* of a parameter file, its defaults filled in as MODEL.md
    section 14 says: home (0.516, 0, 0), det_ja_ratio 0.05, unbounded coordinates, and
    leg_length [0.5 min, 2 max] of the leg lengths at home (from `rpsgen solve` at home)."""
    with open(toml_path, "rb") as f:
        table = tomllib.load(f).get("limits", {})
    home = table.get("home", [0.516, 0.0, 0.0])
    leg = table.get("leg_length")
    if leg is None:
        row = tmp_path / "home.csv"
        row.write_text("t,z,beta,gamma,zd,betad,gammad,zdd,betadd,gammadd\n0," + ",".join(map(repr, home)) + ",0,0,0,0,0,0\n")
        out = tmp_path / "home_out.csv"
        subprocess.run([str(rpsgen), "solve", "--params", str(toml_path), "--trajectory", str(row),
                        "--output", str(out)], check=True)
        legs = [float(load_csv(out)[f"L{i}"][0]) for i in (1, 2, 3)]
        leg = [0.5 * min(legs), 2.0 * max(legs)]
    values = list(leg)
    for name in ("z", "beta", "gamma"):
        values += table.get(name, [-math.inf, math.inf])
    values += list(home) + [table.get("det_ja_ratio", 0.05)]
    return dict(zip(LIMIT_NAMES, map(float, values)))


def states_input_csv(states: dict, path: Path, t_scale: float = 1.0) -> np.ndarray:
    """Writes the states as an FMPy input CSV (time, z .. gammadd), one per second, with the
    last state repeated one second later, and reads it back with fmpy.util.read_csv."""
    n = len(states["z"])
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + STATE_NAMES)
        for k in range(n + 1):
            i = min(k, n - 1)
            w.writerow([repr(k * t_scale)] + [repr(float(states[s][i])) for s in STATE_NAMES])
    return read_csv(str(path))


@pytest.mark.parametrize("kind", ["inverse", "forward"])
def test_validate_fmu_finds_no_problem(fmu_dist, kind):
    problems = validate_fmu(str(fmu_dist[kind]))
    assert problems == [], problems


@pytest.mark.parametrize("kind", ["inverse", "forward"])
def test_validate_fmu_finds_no_problem_with_hydraulics(hydraulic_fmus, kind):
    problems = validate_fmu(str(hydraulic_fmus[kind]))
    assert problems == [], problems


def test_model_structure_declares_direct_feedthrough(fmu_dist, hydraulic_fmus):
    md = read_model_description(fmu_dist["inverse"])
    index = {v.name: i for i, v in enumerate(md.modelVariables)}
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    assert deps["F1"] == set(STATE_NAMES) | set(WRENCH)
    assert deps["fS2y"] == set(STATE_NAMES) | set(WRENCH) and deps["nR3z"] == deps["F1"]
    assert deps["L1"] == {"z", "beta", "gamma"}
    assert deps["Ld2"] == {"z", "beta", "gamma", "zd", "betad", "gammad"}
    assert deps["Ldd2"] == set(STATE_NAMES) and deps["xd"] == deps["Ld2"]
    assert deps["traj_gammad"] == {"gammad"}
    assert set(index) >= set(INVERSE_OUTPUTS)
    hyd = read_model_description(hydraulic_fmus["inverse"])
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in hyd.outputs}
    assert deps["p1"] == deps["margin3"] == deps["P2"] == set(STATE_NAMES) | set(WRENCH)
    assert deps["Q1"] == {"z", "beta", "gamma", "zd", "betad", "gammad"}
    fwd = read_model_description(fmu_dist["forward"])
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in fwd.outputs}
    # The forward FMU's knowns are its continuous states (Model Exchange) and its inputs.
    states = set(STATE_NAMES[:6])
    assert deps["zdd"] == {"F1", "F2", "F3"} | set(WRENCH) | states
    assert deps["z"] == {"z"} and deps["detJA"] == {"z", "beta", "gamma"} and deps["Ld1"] == states
    assert fwd.coSimulation.canInterpolateInputs and fwd.coSimulation.canGetAndSetFMUstate
    units = {v.name: v.unit for v in fwd.modelVariables}
    assert units["F1"] == "N" and units["beta"] == "rad" and units["platform.inertia[2,3]"] == "kg.m2"


def test_inverse_defaults_reproduce_the_golden_paper_trajectory(fmu_dist):
    golden = load_csv(GOLDEN / "paper_trajectory.csv")
    t_end = float(golden["t"][-1])
    # Everything from the FMU: parameters, trajectory = 1, and the DefaultExperiment
    # (0 .. 20 s; FMPy samples at most 1000 steps, so every second golden row).
    res = simulate_fmu(str(fmu_dist["inverse"]))
    dt = float(golden["t"][1] - golden["t"][0])
    rows = np.rint(res["time"] / dt).astype(int)
    assert res["time"][-1] == pytest.approx(t_end) and len(res) > 500
    np.testing.assert_allclose(res["time"], golden["t"][rows], rtol=0, atol=1e-9)
    worst = assert_matches(res, golden, INVERSE_OUTPUTS, slice(None), rows, "paper trajectory")
    # And on the golden file's own grid, every row.
    res = simulate_fmu(str(fmu_dist["inverse"]), output_interval=dt)
    assert len(res) == len(golden["t"])
    worst = max(worst, assert_matches(res, golden, INVERSE_OUTPUTS, slice(None), slice(None), "paper trajectory, 0.01 s"))
    print(f"inverse FMU vs golden paper trajectory ({len(res)} rows, 0..{t_end} s): max rel. diff {worst:.3e}")


def test_inverse_input_mode_from_a_csv_file(fmu_dist, tmp_path):
    ref = load_csv(GOLDEN / "random_paper.csv")
    signals = states_input_csv(ref, tmp_path / "input.csv")
    n = len(ref["z"])
    res = simulate_fmu(str(fmu_dist["inverse"]), start_values={"trajectory": 0}, input=signals,
                       stop_time=float(n), output_interval=1.0)
    # Co-simulation inputs are held over a step: the output recorded at t_(k+1) is the one
    # for the input set at t_k (and the first row for the input at t_0).
    worst = assert_matches(res, ref, INVERSE_OUTPUTS, slice(0, 1), slice(0, 1), "input mode, first row")
    worst = max(worst, assert_matches(res, ref, INVERSE_OUTPUTS, slice(1, n + 1), slice(0, n), "input mode"))
    print(f"inverse FMU, CSV input of {n} random states: max rel. diff {worst:.3e}")


def test_changed_parameters_through_start_values_match_the_reference(fmu_dist, tmp_path, rpsgen):
    # The 45 values of the robot and its workspace limits (h2 has no [limits] table: its
    # defaults, wider than the paper robot's, hold its random states).
    start = {**start_values_from(H2, fmu_dist["inverse"]), **resolved_limits(H2, rpsgen, tmp_path)}
    # Random states with the h2 robot (external wrench, tilted gravity).
    ref = load_csv(GOLDEN / "random_h2.csv")
    signals = states_input_csv(ref, tmp_path / "input.csv")
    n = len(ref["z"])
    res = simulate_fmu(str(fmu_dist["inverse"]), start_values={**start, "trajectory": 0}, input=signals,
                       stop_time=float(n), output_interval=1.0)
    worst = assert_matches(res, ref, INVERSE_OUTPUTS, slice(1, n + 1), slice(0, n), "h2, input mode")

    # The paper trajectory with the h2 robot against `rpsgen solve --params params/h2.toml`.
    out = tmp_path / "h2.csv"
    subprocess.run([str(rpsgen), "solve", "--params", str(H2), "--paper", "--t-end", "5", "--dt", "0.01",
                    "--output", str(out)], check=True)
    solved = load_csv(out)
    res = simulate_fmu(str(fmu_dist["inverse"]), start_values=start, stop_time=5.0, output_interval=0.01)
    assert len(res) == len(solved["t"])
    worst = max(worst, assert_matches(res, solved, INVERSE_OUTPUTS, slice(None), slice(None), "h2, paper trajectory"))
    print(f"inverse FMU with h2 start values: max rel. diff {worst:.3e}")

    # The comparison has teeth: 1 % more platform mass is seen.
    res = simulate_fmu(str(fmu_dist["inverse"]), start_values={**start, "platform.mass": start["platform.mass"] * 1.01},
                       stop_time=1.0, output_interval=0.01)
    with pytest.raises(AssertionError):
        assert_matches(res, solved, ["F1"], slice(None), slice(0, len(res)), "perturbed")


def assert_matches_by_unit(result, reference: dict, names, units: dict, what: str) -> float:
    """Like assert_matches, with each output's scale the largest magnitude of all outputs of
    its unit (some outputs are zero but for rounding: nR1x, leg 1's moment about its own
    revolute axis, is 1e-12 N.m in one engine and -4e-14 N.m in the other)."""
    scale = {}
    for name in names:
        scale[units[name]] = max(scale.get(units[name], 0.0), float(np.max(np.abs(reference[name]))))
    worst = 0.0
    for name in names:
        got, want = np.asarray(result[name]), np.asarray(reference[name])
        rel = np.abs(got - want) / max(scale[units[name]], 1e-300)
        k = int(np.argmax(rel))
        assert rel[k] <= RTOL, f"{what}: {name} row {k}: FMU {got[k]!r} vs reference {want[k]!r} (rel {rel[k]:.3e})"
        worst = max(worst, float(rel[k]))
    return worst


@pytest.mark.parametrize("robot", ["paper", "hydraulics"])
def test_every_design_output_matches_the_reference_solver(fmu_dist, hydraulic_fmus, hydraulic_params, rpsgen,
                                                          tmp_path, robot):
    """Every registry output of the inverse FMU (motion, joint reactions and, for the robot
    with a [hydraulics] table, the hydraulic quantities) along the paper trajectory against
    `rpsgen solve --engine reference --outputs all` (rps3_reference::design_outputs), and
    traj_z .. traj_gammadd against the trajectory itself."""
    fmu = fmu_dist["inverse"] if robot == "paper" else hydraulic_fmus["inverse"]
    params = [] if robot == "paper" else ["--params", str(hydraulic_params)]
    groups = "motion,reactions" if robot == "paper" else "all"
    out = tmp_path / "all.csv"
    subprocess.run([str(rpsgen), "solve", *params, "--paper", "--t-end", "5", "--dt", "0.01", "--outputs", groups,
                    "--engine", "reference", "--output", str(out)], check=True)
    ref = load_csv(out)
    names = [n for n in ref if n != "t"]
    md = read_model_description(fmu)
    units = {v.name: v.unit for v in md.modelVariables}
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert set(names) <= outputs, set(names) - outputs
    assert len(names) == (44 if robot == "paper" else 59)
    res = simulate_fmu(str(fmu), stop_time=5.0, output_interval=0.01)
    assert len(res) == len(ref["t"])
    worst = assert_matches_by_unit(res, ref, names, units, f"{robot}: design outputs")
    t = res["time"]
    traj = {"traj_z": np.full_like(t, 0.516), "traj_beta": 0.03 * np.sin(t), "traj_gamma": 0.03 * np.cos(t),
            "traj_zd": 0 * t, "traj_betad": 0.03 * np.cos(t), "traj_gammad": -0.03 * np.sin(t),
            "traj_zdd": 0 * t, "traj_betadd": -0.03 * np.sin(t), "traj_gammadd": -0.03 * np.cos(t)}
    for name, want in traj.items():
        np.testing.assert_allclose(res[name], want, rtol=0, atol=1e-15, err_msg=name)
    print(f"inverse FMU ({robot}): {len(names)} registry outputs over 0..5 s vs rps3_reference: max rel. diff {worst:.3e}")


def test_the_wrench_inputs_equal_changing_the_parameters(fmu_dist, tmp_path):
    """The external wrench as inputs (frame B) gives the outputs of the same wrench added to
    the parameters platform.external_force / external_torque, in both FMUs; a wrench that
    changes during the run (an input signal) is followed."""
    u = [150.0, -80.0, -2000.0, 60.0, -40.0, 90.0]
    as_params = dict(zip(WRENCH_PARAMS, u))
    as_inputs = dict(zip(WRENCH, u))
    inv = fmu_dist["inverse"]
    a = simulate_fmu(str(inv), start_values=as_params, stop_time=2.0, output_interval=0.01)
    b = simulate_fmu(str(inv), start_values=as_inputs, stop_time=2.0, output_interval=0.01)
    plain = simulate_fmu(str(inv), stop_time=2.0, output_interval=0.01)
    names = [n for n in a.dtype.names if n != "time"]
    for n in names:
        assert np.array_equal(a[n], b[n]), n
    assert np.max(np.abs(a["F1"] - plain["F1"])) > 100.0 and np.array_equal(a["L1"], plain["L1"])
    # A step of F_ext_z at t = 1 s as an input signal: before it the plain forces, after it
    # those with the parameter.
    signal = np.array([(0.0, 0.0), (0.995, 0.0), (1.0, -2000.0), (2.0, -2000.0)], dtype=[("time", float), ("F_ext_z", float)])
    c = simulate_fmu(str(inv), input=signal, stop_time=2.0, output_interval=0.01)
    d = simulate_fmu(str(inv), start_values={"platform.external_force[3]": -2000.0}, stop_time=2.0, output_interval=0.01)
    before, after = c["time"] < 0.995, c["time"] > 1.005
    assert np.array_equal(c["F2"][before], plain["F2"][before]) and np.array_equal(c["F2"][after], d["F2"][after])
    fwd = fmu_dist["forward"]
    a = simulate_fmu(str(fwd), start_values=as_params, stop_time=0.5, output_interval=0.01)
    b = simulate_fmu(str(fwd), start_values=as_inputs, stop_time=0.5, output_interval=0.01)
    for n in ("z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"):
        assert np.array_equal(a[n], b[n]), n
    assert abs(a["z"][-1] - 0.516) > 1e-3, "the wrench must move the forward FMU's platform"


#: A second motion file for the FMU (absolute path): trapezoid moves starting at t = 2 s.
TRAPEZOID_MOTION = """profile = "trapezoid"
max_acceleration = [0.05, 0.02, 0.02]
dt = 0.02
[[waypoint]]
t = 2.0
z = 0.5
beta = 0.0
gamma = 0.02
[[waypoint]]
t = 6.0
z = 0.54
beta = -0.03
gamma = 0.0
[[waypoint]]
t = 9.0
z = 0.47
beta = 0.01
gamma = -0.02
"""


@pytest.mark.parametrize("which", ["lift.toml from resources", "trapezoid by absolute path"])
def test_trajectory_mode_follows_a_motion_file_like_rpsgen_solve(fmu_dist, rpsgen, tmp_path, which):
    """motion_file (a String parameter) against `rpsgen solve --motion FILE --engine reference`
    on its own sample grid: the example lift.toml shipped in the FMU's resources folder, given
    by name, and a trapezoid motion given by an absolute path."""
    import zipfile

    fmu = fmu_dist["inverse"]
    if which.startswith("lift"):
        path = tmp_path / "lift.toml"
        with zipfile.ZipFile(fmu) as z:
            path.write_bytes(z.read("resources/lift.toml"))
        given, dt = "lift.toml", 0.01
    else:
        path = tmp_path / "trapezoid.toml"
        path.write_text(TRAPEZOID_MOTION)
        given, dt = str(path), 0.02
    out = tmp_path / "motion.csv"
    subprocess.run([str(rpsgen), "solve", "--motion", str(path), "--dt", repr(dt), "--outputs", "motion,reactions",
                    "--engine", "reference", "--output", str(out)], check=True)
    ref = load_csv(out)
    t0, t1 = float(ref["t"][0]), float(ref["t"][-1])
    res = simulate_fmu(str(fmu), start_values={"motion_file": given}, start_time=t0, stop_time=t1, output_interval=dt)
    assert len(res) == len(ref["t"]), (len(res), len(ref["t"]))
    np.testing.assert_allclose(res["time"], ref["t"], rtol=0, atol=1e-9)
    md = read_model_description(fmu)
    units = {v.name: v.unit for v in md.modelVariables}
    names = [n for n in ref if n != "t"]
    worst = assert_matches_by_unit(res, ref, names, units, f"motion file {which}")
    # The forces are those of the file's motion, not the paper trajectory's.
    paper = simulate_fmu(str(fmu), start_time=t0, stop_time=t1, output_interval=dt)
    assert np.max(np.abs(paper["F1"] - res["F1"])) > 10.0
    print(f"inverse FMU, motion_file = {given!r} ({len(res)} rows, {t0}..{t1} s): forces and reactions vs "
          f"`rpsgen solve --motion`: max rel. diff {worst:.3e}")


def test_a_bad_motion_file_is_an_error_naming_the_file(fmu_dist, tmp_path):
    bad = tmp_path / "low.toml"
    bad.write_text("[[waypoint]]\nt = 0.0\nz = 0.516\nbeta = 0.0\ngamma = 0.0\n"
                   "[[waypoint]]\nt = 2.0\nz = 0.3\nbeta = 0.0\ngamma = 0.0\n")
    messages = []
    with pytest.raises(Exception):
        simulate_fmu(str(fmu_dist["inverse"]), start_values={"motion_file": str(bad)}, stop_time=1.0,
                     logger=recording_logger(messages))
    errors = [m for s, c, m in messages if c == "logStatusError"]
    assert errors and f"{bad}: waypoint[2] (t = 2 s) is outside the workspace" in errors[0], messages


def _slave(path, name):
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    return md, {v.name: v.valueReference for v in md.modelVariables}, fmu


def test_directional_derivatives_through_fmpy_equal_rpsgen_linearize(fmu_dist, rpsgen):
    """fmi2GetDirectionalDerivative through FMPy's low-level API: the inverse FMU's dF/dq,
    dF/dqd and M, and the forward FMU's dqdd/dF (B's lower block), against `rpsgen linearize`
    at the same state (exact on both sides; the Rust ABI tests compare with rps3-reference)."""
    import json

    state = [0.5, 0.02, 0.01, 0.01, -0.02, 0.03, 0.1, -0.2, 0.3]
    lin = json.loads(subprocess.run([str(rpsgen), "linearize", "--state", ",".join(map(repr, state))],
                                    check=True, capture_output=True, text=True).stdout)
    md, vr, fmu = _slave(fmu_dist["inverse"], "dd_inverse")
    assert md.coSimulation.providesDirectionalDerivative
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["trajectory"]], [0])
    fmu.exitInitializationMode()
    fmu.setReal([vr[n] for n in STATE_NAMES], state)
    forces = [vr[n] for n in ("F1", "F2", "F3")]
    worst = 0.0
    for k, known in enumerate(STATE_NAMES):
        col = np.array(fmu.getDirectionalDerivative(forces, [vr[known]], [1.0]))
        want = np.array([row[k % 3] for row in lin[["dF_dq", "dF_dqd", "M"][k // 3]]])
        rel = float(np.max(np.abs(col - want)) / np.max(np.abs(want)))
        assert rel <= RTOL, (known, col, want)
        worst = max(worst, rel)
    # Every output has a derivative with respect to every input (the reactions with respect
    # to the pose too); a parameter is not a known: an error.
    assert np.isfinite(fmu.getDirectionalDerivative([vr["fS1x"], vr["Ld1"]], [vr["z"]], [1.0])).all()
    with pytest.raises(FMICallException):
        fmu.getDirectionalDerivative([vr["fS1x"]], [vr["platform.mass"]], [1.0])
    fmu.freeInstance()
    md, vr, fmu = _slave(fmu_dist["forward"], "dd_forward")
    assert md.coSimulation.providesDirectionalDerivative
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr[f"{n}_start"] for n in STATE_NAMES[:6]], state[:6])
    fmu.exitInitializationMode()
    u = fmu.getReal([vr[n] for n in ("F1", "F2", "F3")])
    lin = json.loads(subprocess.run([str(rpsgen), "linearize", "--state", ",".join(map(repr, state[:6])), "--force",
                                     ",".join(map(repr, u))], check=True, capture_output=True, text=True).stdout)
    qdd = [vr[n] for n in ("zdd", "betadd", "gammadd")]
    for k, known in enumerate(("F1", "F2", "F3")):
        col = np.array(fmu.getDirectionalDerivative(qdd, [vr[known]], [1.0]))
        want = np.array([lin["B"][3 + r][k] for r in range(3)])
        rel = float(np.max(np.abs(col - want)) / np.max(np.abs(want)))
        assert rel <= RTOL, (known, col, want)
        worst = max(worst, rel)
    fmu.terminate()
    fmu.freeInstance()
    print(f"fmi2GetDirectionalDerivative through FMPy vs rpsgen linearize: max rel. diff {worst:.3e}")


#: Model Exchange (CVode, relative tolerance 1e-10) against co-simulation (RK4, 1 ms) over
#: 1 s of the forward FMU pushed off its rest (measured 3.2e-9 m, rad and their rates).
ME_CS_TOL = 1e-6


def test_model_exchange_and_co_simulation_agree_under_fmpy(fmu_dist):
    """The same archives as Model Exchange FMUs under FMPy's CVode: the forward FMU's states
    z .. gammad (derivatives der(z) .. der(gammad)) agree with its co-simulation run over 1 s
    with the same inputs, and the inverse FMU (no states) reproduces its co-simulation run of
    the paper trajectory."""
    fwd = fmu_dist["forward"]
    md = read_model_description(fwd)
    assert md.numberOfContinuousStates == 6
    assert [d.variable.name for d in md.derivatives] == ["der(z)", "der(beta)", "der(gamma)", "der(zd)", "der(betad)", "der(gammad)"]
    assert [d.variable.derivative.name for d in md.derivatives] == STATE_NAMES[:6]
    hold = {v.name: float(v.start) for v in md.modelVariables if v.name in ("F1", "F2", "F3")}
    push = {"F1": hold["F1"] + 15.0, "F2": hold["F2"] - 5.0, "F_ext_x": 10.0}
    me = simulate_fmu(str(fwd), fmi_type="ModelExchange", stop_time=1.0, output_interval=0.01, start_values=push,
                      relative_tolerance=1e-10)
    cs = simulate_fmu(str(fwd), fmi_type="CoSimulation", stop_time=1.0, output_interval=0.01, start_values=push)
    assert len(me) == len(cs) == 101
    diff = max(float(np.max(np.abs(me[n] - cs[n]))) for n in STATE_NAMES[:6])
    moved = float(np.max(np.abs(cs["z"] - 0.516)))
    print(f"forward FMU over 1 s: Model Exchange (CVode) vs co-simulation (RK4 1 ms): max |diff| {diff:.3e} "
          f"(the platform moved by {moved:.3e} m)")
    assert diff <= ME_CS_TOL and moved > 1e-4
    inv = fmu_dist["inverse"]
    assert read_model_description(inv).numberOfContinuousStates == 0
    me = simulate_fmu(str(inv), fmi_type="ModelExchange", stop_time=5.0, output_interval=0.01)
    cs = simulate_fmu(str(inv), fmi_type="CoSimulation", stop_time=5.0, output_interval=0.01)
    assert len(me) == len(cs)
    for n in INVERSE_OUTPUTS + ["fS1y", "nR2x", "Ldd3"]:
        np.testing.assert_allclose(me[n], cs[n], rtol=1e-12, atol=1e-9, err_msg=n)


def paper_q(t):
    return np.stack([np.full_like(t, 0.516), 0.03 * np.sin(t), 0.03 * np.cos(t)])


def paper_qd(t):
    return np.stack([np.zeros_like(t), 0.03 * np.cos(t), -0.03 * np.sin(t)])


def test_forward_fmu_driven_by_the_reference_forces_recovers_the_trajectory(fmu_dist, rpsgen, tmp_path):
    forces = tmp_path / "forces.csv"
    subprocess.run([str(rpsgen), "solve", "--paper", "--t-end", repr(CLOSED_LOOP_T_END), "--dt", repr(CLOSED_LOOP_DT),
                    "--output", str(forces)], check=True)
    ref = load_csv(forces)
    path = fmu_dist["forward"]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    t, F = ref["t"], np.stack([ref["F1"], ref["F2"], ref["F3"]])
    h = float(t[1] - t[0])
    n = len(t) - 1
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="closed_loop")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr[n] for n in PAPER_START], list(PAPER_START.values()))
    fmu.exitInitializationMode()
    force_vrs = [vr["F1"], vr["F2"], vr["F3"]]
    q_vrs = [vr[n] for n in ("z", "beta", "gamma", "zd", "betad", "gammad")]
    q = [fmu.getReal(q_vrs)]
    for k in range(n):
        # The parabola through the samples j-1, j, j+1, with j = k inside the table.
        j = min(max(k, 1), n - 1)
        f0, fm, fp = F[:, j], F[:, j - 1], F[:, j + 1]
        d2 = (fp - 2 * f0 + fm) / h**2
        d1 = (fp - fm) / (2 * h) + d2 * (t[k] - t[j])  # its slope at t_k
        fmu.setReal(force_vrs, list(F[:, k]))
        fmu.setRealInputDerivatives(force_vrs, [1, 1, 1], list(d1))
        fmu.setRealInputDerivatives(force_vrs, [2, 2, 2], list(d2))
        fmu.doStep(currentCommunicationPoint=t[k], communicationStepSize=t[k + 1] - t[k])
        q.append(fmu.getReal(q_vrs))
    fmu.terminate()
    fmu.freeInstance()
    x = np.array(q).T
    err = np.abs(x[:3] - paper_q(t))
    err_rate = np.abs(x[3:] - paper_qd(t))
    per_second = [f"{err[:, : int(round(s / h)) + 1].max():.2e}" for s in range(1, int(CLOSED_LOOP_T_END) + 1)]
    print(f"closed loop, reference forces every {h} s with input derivatives: max |error| over 5 s: "
          f"z {err[0].max():.3e} m, beta {err[1].max():.3e} rad, gamma {err[2].max():.3e} rad; "
          f"up to t = 1, 2, .. s: {per_second}; rates: max |error| {err_rate.max():.3e} m/s, rad/s")
    assert err.max() <= CLOSED_LOOP_TOL, f"closed loop drifted by {err.max():.3e} (tolerance {CLOSED_LOOP_TOL:g})"
    assert err_rate.max() <= CLOSED_LOOP_RATE_TOL, f"rates drifted by {err_rate.max():.3e}"


def test_forward_fmu_under_fmpys_master_with_a_force_input(fmu_dist, rpsgen, tmp_path):
    forces = tmp_path / "forces.csv"
    subprocess.run([str(rpsgen), "solve", "--paper", "--t-end", repr(CLOSED_LOOP_ZOH_T_END), "--dt",
                    repr(CLOSED_LOOP_DT), "--output", str(forces)], check=True)
    ref = load_csv(forces)
    signals = np.array(list(zip(ref["t"], ref["F1"], ref["F2"], ref["F3"])),
                       dtype=[("time", float), ("F1", float), ("F2", float), ("F3", float)])
    res = simulate_fmu(str(fmu_dist["forward"]), input=signals, stop_time=CLOSED_LOOP_ZOH_T_END,
                       start_values=PAPER_START, output_interval=CLOSED_LOOP_DT,
                       output=["z", "beta", "gamma", "detJA"])
    err = np.abs(np.stack([res["z"], res["beta"], res["gamma"]]) - paper_q(res["time"]))
    print(f"forward FMU under simulate_fmu (zero-order hold, {CLOSED_LOOP_DT} s): max |error| over "
          f"{CLOSED_LOOP_ZOH_T_END} s {err.max():.3e}")
    assert err.max() <= CLOSED_LOOP_ZOH_TOL
    assert np.all(np.isfinite(res["detJA"]))


@pytest.mark.parametrize("kind,model", [("inverse", "RPS3InverseDynamics"), ("forward", "RPS3ForwardDynamics")])
def test_archive_layout_and_documentation(fmu_dist, kind, model):
    import html
    import zipfile

    with zipfile.ZipFile(fmu_dist[kind]) as z:
        names = set(z.namelist())
        motion = {"resources/lift.toml"} if kind == "inverse" else set()
        # The C runtime's binaries of the three platforms (one universal darwin64 file) and its
        # sources (fmu/src/sources.rs); resources/params.txt is the parameter file it reads.
        binaries = {f"binaries/linux64/{model}.so", f"binaries/win64/{model}.dll", f"binaries/darwin64/{model}.dylib"}
        sources = {n for n in names if n.startswith("sources/")}
        assert {"sources/rps3_fmi2.c", "sources/rps3_kernels.c", "sources/rps3_fmu.h"} <= sources, sources
        assert names == {"modelDescription.xml", "model.png", "documentation/index.html", "resources/params.toml",
                         "resources/params.txt", "resources/model.txt"} | binaries | sources | motion, names
        doc = html.unescape(z.read("documentation/index.html").decode())
        record = z.read("resources/model.txt").decode().split()
    md = read_model_description(fmu_dist[kind])
    # Both interfaces, one shared library.
    assert md.coSimulation.modelIdentifier == model and md.modelExchange.modelIdentifier == model
    assert md.generationTool.startswith("rpsgen ")
    assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}", md.guid)
    assert md.guid in doc
    assert record == [model, md.guid]
    assert md.defaultExperiment.startTime == "0.0" or float(md.defaultExperiment.startTime) == 0.0
    for v in md.modelVariables:
        assert f"<td>{v.name}</td>" in doc, f"{v.name} missing from documentation/index.html"
        assert v.description, f"{v.name} has no description"
        if v.type == "Real":
            assert v.unit, f"{v.name} has no unit"


def discards(messages):
    return [m for s, c, m in messages if c == "logStatusDiscard" and s == 2]


def recording_logger(messages):
    def logger(component, instance, status, category, message):
        messages.append((status, category.decode(), message.decode()))
    return logger


@pytest.mark.parametrize("kind", ["inverse", "forward"])
def test_the_limits_are_parameters_with_the_robots_values(fmu_dist, kind):
    md = read_model_description(fmu_dist[kind])
    start = {v.name: v.start for v in md.modelVariables}
    # The paper robot's [limits] table (params/paper.toml) and the defaults of MODEL.md section 14.
    assert [start[n] for n in LIMIT_NAMES] == ["0.3", "0.6", "-INF", "INF", "-INF", "INF", "-INF", "INF",
                                                "0.516", "0.0", "0.0", "0.05"]
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["limits.leg_length[1]"] == "m" and units["limits.beta[2]"] == "rad" and units["limits.det_ja_ratio"] == "1"
    assert {c.name for c in md.logCategories} >= {"logStatusError", "logStatusDiscard", "logStatusWarning", "logCalls"}


def test_the_forward_default_experiment_stays_at_rest_at_home(fmu_dist):
    md = read_model_description(fmu_dist["forward"])
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None}
    assert [start[f"{n}_start"] for n in STATE_NAMES[:6]] == [start["limits.home[1]"], start["limits.home[2]"],
                                                             start["limits.home[3]"], 0.0, 0.0, 0.0]
    messages = []
    # Nothing but the FMU: its DefaultExperiment, start values and default inputs.
    res = simulate_fmu(str(fmu_dist["forward"]), logger=recording_logger(messages))
    assert res["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime))
    dev = max(float(np.max(np.abs(res["z"] - 0.516))),
              *(float(np.max(np.abs(res[n]))) for n in ["beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"]))
    final = {n: float(res[n][-1]) for n in STATE_NAMES[:6]}
    print(f"forward FMU, default experiment (0..{res['time'][-1]} s): final state {final}; largest deviation from home at rest {dev:.2e}")
    assert dev < 1e-6, final
    assert not [m for m in messages if m[0] != 0], messages


def test_a_forward_run_out_of_the_workspace_ends_at_the_last_valid_point_under_simulate_fmu(fmu_dist):
    """Driven by forces alone the robot is open-loop unstable; pushed by +-500 N on legs 2
    and 3 it tilts into the singularity near beta = 0.245 rad. The step that would leave the
    workspace returns fmi2Discard, fmi2Terminated is true, and FMPy ends the run at
    fmi2LastSuccessfulTime with every recorded output inside the limits."""
    md = read_model_description(fmu_dist["forward"])
    start = {v.name: float(v.start) for v in md.modelVariables if v.name in ("F1", "F2", "F3")}
    push = {"F1": start["F1"], "F2": start["F2"] + 500.0, "F3": start["F3"] - 500.0}
    messages = []
    res = simulate_fmu(str(fmu_dist["forward"]), start_values=push, stop_time=5.0, output_interval=0.01,
                       logger=recording_logger(messages))
    found = discards(messages)
    assert len(found) == 1 and "limits.det_ja_ratio" in found[0], messages
    assert not [m for m in messages if m[0] == 3], messages
    t_end = float(res["time"][-1])
    assert 1.0 < t_end < 2.0, t_end
    det_home = float(res["detJA"][0])
    assert np.all(res["detJA"] / det_home >= 0.05)
    for leg in ("L1", "L2", "L3"):
        assert np.all((res[leg] >= 0.3) & (res[leg] <= 0.6))
    print(f"forward FMU pushed into the singularity: simulate_fmu ended at t = {t_end} s, beta = {res['beta'][-1]:.4f} rad, "
          f"det JA / det JA(home) = {res['detJA'][-1] / det_home:.4f}; the FMU logged: {found[0]}")


def test_a_trajectory_into_the_singularity_ends_at_the_last_valid_point_under_simulate_fmu(fmu_dist):
    messages = []
    res = simulate_fmu(str(fmu_dist["inverse"]), start_values={"paper.beta_amplitude": 0.3, "paper.gamma_amplitude": 0.0},
                       stop_time=5.0, output_interval=0.01, logger=recording_logger(messages))
    found = discards(messages)
    assert len(found) == 1 and "is below limits.det_ja_ratio 0.05" in found[0], messages
    t_end = float(res["time"][-1])
    # The ratio passes 0.05 near beta = 0.235 rad (t = 0.9 s); the singular pose is at 0.245 rad.
    assert 0.85 < t_end < 0.95 and 0.3 * math.sin(t_end) < 0.236, t_end
    assert np.all(np.isfinite(res["F1"])) and np.max(np.abs(res["F1"])) < 1e6
    print(f"inverse FMU, beta = 0.3 sin t: simulate_fmu ended at t = {t_end} s (beta = {0.3 * math.sin(t_end):.4f} rad), "
          f"forces there {res['F1'][-1]:.1f}, {res['F2'][-1]:.1f}, {res['F3'][-1]:.1f} N")


def test_input_mode_refuses_a_state_outside_the_workspace_under_simulate_fmu(fmu_dist, tmp_path):
    """Inputs outside the workspace are refused: fmi2DoStep and fmi2GetReal return fmi2Discard
    (FMPy raises it), the log names the limit, and no forces of that state are produced."""
    rows = {s: [0.0] * 4 for s in STATE_NAMES}
    rows["z"] = [0.516, 0.5, 0.45, 0.35]  # leg lengths 0.437 .. 0.264 m; the last is below 0.30 m
    signals = states_input_csv(rows, tmp_path / "input.csv")
    messages = []
    recorded = []
    with pytest.raises(FMICallException) as e:
        simulate_fmu(str(fmu_dist["inverse"]), start_values={"trajectory": 0}, input=signals, stop_time=5.0,
                     output_interval=1.0, logger=recording_logger(messages),
                     step_finished=lambda time, recorder: recorded.append(time) or True)
    assert e.value.status == 2, e.value
    found = discards(messages)
    assert found and "m is below limits.leg_length min 0.3 m" in found[0], messages
    assert found[0].startswith("fmi2DoStep: the step from 3 s by 1 s is discarded: "), found
    assert not [m for m in messages if m[0] == 3], messages


@pytest.mark.parametrize("kind", ["inverse", "forward"])
def test_metadata_as_fmpy_reads_it(fmu_dist, hydraulic_fmus, kind):
    """The model description's metadata through FMPy's reader: a declared type of the
    variable's own unit for every Real variable, display units defined for their unit, the
    validated bounds, trajectory as an Enumeration, the header's date, author and license, the
    source files of both interfaces."""
    for md in (read_model_description(fmu_dist[kind]), read_model_description(hydraulic_fmus[kind])):
        display = {u.name: {d.name: d.factor for d in u.displayUnits} for u in md.unitDefinitions}
        types = {t.name: t for t in md.typeDefinitions}
        used = set()
        for v in md.modelVariables:
            if v.type == "String":
                continue
            assert v.declaredType is not None, f"{v.name} has no declaredType"
            used.add(v.declaredType.name)
            if v.type == "Real":
                t = v.declaredType
                assert t.unit == v.unit and t.quantity, (v.name, t.unit, v.unit)
                assert t.displayUnit is None or t.displayUnit in display[t.unit], (v.name, t.displayUnit)
                lo = v.min if v.min is not None else t.min
                hi = v.max if v.max is not None else t.max
                if v.start is not None:
                    assert lo is None or float(lo) <= float(v.start), (v.name, lo, v.start)
                    assert hi is None or float(v.start) <= float(hi), (v.name, v.start, hi)
        assert used == set(types), set(types) ^ used
        assert display["rad"]["deg"] == pytest.approx(180 / math.pi, rel=1e-15)
        assert display["N"]["kN"] == 1e-3 and display["m"]["mm"] == 1e3
        variables = {v.name: v for v in md.modelVariables}
        assert float(variables["platform.mass"].min) == 0.0
        assert (float(variables["limits.det_ja_ratio"].min), float(variables["limits.det_ja_ratio"].max)) == (0.0, 1.0)
        assert variables["gravity[3]"].min is None and variables["leg[2].base[1]"].max is None
        if kind == "inverse":
            t = variables["trajectory"]
            assert t.type == "Enumeration" and int(t.start) == 1
            assert [(i.name, int(i.value)) for i in t.declaredType.items] == [("inputs", 0), ("builtin", 1)]
        else:
            assert float(variables["integrator_step"].min) == 0.0
        assert re.fullmatch(r"\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z", md.generationDateAndTime), md.generationDateAndTime
        assert md.license == "MIT OR Apache-2.0" and md.author and md.generationDateAndTime[:4] in md.copyright
        sources = [s for c in md.buildConfigurations for fs in c.sourceFileSets for s in fs.sourceFiles]
        assert sources, "no SourceFiles"
        assert all(s.endswith(".c") for s in sources), sources


def test_the_trajectory_enumeration_is_set_and_read_as_an_integer(fmu_dist):
    """FMI 2.0 sets and gets enumerations with fmi2SetInteger / fmi2GetInteger: both items
    round-trip, and input mode (0) then follows the inputs."""
    path = fmu_dist["inverse"]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="enum")
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        assert fmu.getInteger([vr["trajectory"]]) == [1]
        fmu.setInteger([vr["trajectory"]], [0])
        assert fmu.getInteger([vr["trajectory"]]) == [0]
        fmu.setReal([vr["z"]], [0.5])
        fmu.exitInitializationMode()
        assert fmu.getReal([vr["traj_z"]]) == [0.5]
        fmu.terminate()
    finally:
        fmu.freeInstance()
