"""The forward FMU in a control loop, with FMPy: computed-torque control against feedforward.

The plant is RPS3ForwardDynamics.fmu (forces in, motion out); the controller's model is
RPS3InverseDynamics.fmu in input mode (`trajectory = 0`): every 1 ms it gets the measured
state with the commanded acceleration

    qdd_cmd = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q),   Kp = w^2, Kd = 2 w, w = 2 pi * 2 Hz

and returns the forces u = F(q, qd, qdd_cmd) the plant receives for the next step. The
reference is the paper trajectory. Three runs:

- closed loop: tracks;
- open loop: the exact feedforward forces F(q_ref, qd_ref, qdd_ref) alone. Driven by forces the
  robot is open-loop unstable (MODEL.md section 13, growth rate about 2.2 1/s): the error grows
  until the plant leaves its workspace and its step returns fmi2Discard;
- closed loop with the plant's platform mass +10 % (the controller keeps the nominal model).

    python examples/fmu/closed_loop.py --fmus dist/fmu [--t-end 20] [--plot docs/closed-loop-fmu.svg]

prints the largest tracking errors of each run (and writes the picture of the README).
"""

import argparse
import io
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard

BANDWIDTH = 2.0 * math.pi * 2.0
KP, KD = BANDWIDTH**2, 2.0 * BANDWIDTH
STEP = 1e-3
STATE = ["z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"]
COMMAND = ".venv/bin/python examples/fmu/closed_loop.py --fmus dist/fmu --plot docs/closed-loop-fmu.svg"


def reference(t):
    """The paper trajectory: q, qd, qdd."""
    s, c = math.sin(t), math.cos(t)
    return (np.array([0.516, 0.03 * s, 0.03 * c]), np.array([0.0, 0.03 * c, -0.03 * s]),
            np.array([0.0, -0.03 * s, -0.03 * c]))


class Fmu:
    """One co-simulation instance, addressed by variable names."""

    def __init__(self, path, name, start, discrete=None):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        types = {v.name: v.type for v in self.md.modelVariables}
        self.dir = extract(str(path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(start)
        for n, v in (discrete or {}).items():
            if types[n] in ("Integer", "Enumeration"):
                self.fmu.setInteger([self.vr[n]], [int(v)])
            else:
                self.fmu.setBoolean([self.vr[n]], [bool(v)])
        self.fmu.exitInitializationMode()

    def set(self, values):
        self.fmu.setReal([self.vr[n] for n in values], [float(v) for v in values.values()])

    def get(self, names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def step(self, t):
        """One communication step; False when the FMU refuses it with fmi2Discard (the step
        would leave the workspace)."""
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        except FMICallException as e:
            if e.status != fmi2Discard:
                raise
            return False
        return True

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def run(fmus: Path, t_end: float, mode: str):
    """One run; returns (t, |error| of z, beta, gamma per step, time the plant stopped or None)."""
    q0, qd0, _ = reference(0.0)
    start = {f"{n}_start": v for n, v in zip(STATE[:6], [*q0, *qd0])}
    if mode == "heavy":
        plant_md = read_model_description(str(fmus / "RPS3ForwardDynamics.fmu"))
        mass = next(float(v.start) for v in plant_md.modelVariables if v.name == "platform.mass")
        start["platform.mass"] = 1.1 * mass
    plant = Fmu(fmus / "RPS3ForwardDynamics.fmu", "plant", start)
    model = Fmu(fmus / "RPS3InverseDynamics.fmu", "controller", {}, {"trajectory": 0})
    steps = int(round(t_end / STEP))
    times, errors, stopped = [], [], None
    for k in range(steps):
        t = k * STEP
        q_ref, qd_ref, qdd_ref = reference(t)
        x = plant.get(STATE[:6])
        q, qd = x[:3], x[3:]
        times.append(t)
        errors.append(np.abs(q_ref - q))
        if mode == "open":
            model.set(dict(zip(STATE, [*q_ref, *qd_ref, *qdd_ref])))
        else:
            qdd_cmd = qdd_ref + KD * (qd_ref - qd) + KP * (q_ref - q)
            model.set(dict(zip(STATE, [*q, *qd, *qdd_cmd])))
        if not model.step(t):
            stopped = t
            break
        plant.set(dict(zip(["F1", "F2", "F3"], model.get(["F1", "F2", "F3"]))))
        if not plant.step(t):
            stopped = t
            break
    plant.close()
    model.close()
    return np.array(times), np.array(errors), stopped


def plot(results, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.6))
    labels = {"closed": "computed torque, 2 Hz", "heavy": "computed torque, plant mass +10 %",
              "open": "feedforward only (open loop)"}
    for mode, (t, e, stopped) in results.items():
        ax.semilogy(t, np.maximum(e.max(axis=1), 1e-12), label=labels[mode] + (f", left the workspace at {stopped:.2f} s"
                                                                               if stopped is not None else ""))
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("max(|z error| m, |beta|, |gamma error| rad)")
    ax.set_title("Forward FMU in a loop with FMPy (1 ms steps, paper trajectory)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="lower right", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    svg = buf.getvalue().decode("utf-8")
    svg = svg[svg.index("<svg"):]
    numbers = "; ".join(f"{mode}: {e.max(axis=0).tolist()} stopped {stopped}" for mode, (_, e, stopped) in results.items())
    header = ("<!-- Generated by examples/fmu/closed_loop.py (the command is in the desc element); do not edit. -->\n"
              f"<!-- measured: {numbers} -->\n")
    open_tag_end = svg.index(">", svg.index("<svg")) + 1
    svg = svg[:open_tag_end] + f"\n <desc>Generated by `{COMMAND}`; do not edit.</desc>" + svg[open_tag_end:]
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".closed_loop.", suffix=".svg")
    with open(fd, "w", encoding="utf-8") as f:
        f.write(header + svg)
    Path(tmp).chmod(0o644)
    Path(tmp).replace(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmus", type=Path, required=True, help="the folder holding both FMUs (dist/fmu)")
    ap.add_argument("--t-end", type=float, default=20.0)
    ap.add_argument("--plot", type=Path)
    args = ap.parse_args(argv)
    results = {mode: run(args.fmus, args.t_end, mode) for mode in ("closed", "open", "heavy")}
    for mode, (t, e, stopped) in results.items():
        worst = e.max(axis=0)
        end = f"left the workspace at t = {stopped:.3f} s" if stopped is not None else f"tracked {args.t_end:g} s"
        print(f"{mode}: {end}; max error z {worst[0]:.3e} m, beta {worst[1]:.3e} rad, gamma {worst[2]:.3e} rad")
    if args.plot:
        plot(results, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
