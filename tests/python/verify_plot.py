"""Draws the rpsgen-versus-MuJoCo picture (like the paper's Fig. 8, which compared with ADAMS).

Usage, from the repository root:

    .venv/bin/python tests/python/verify_plot.py --rpsgen target/release/rpsgen --out docs/mujoco-verification.svg

Options: --params FILE (default: params/paper.toml, via rpsgen's embedded default), --t-end S (20),
--dt S (0.01). It runs `rpsgen solve --paper`, solves the same states with the MuJoCo model of
rps3_mujoco.py, and writes an SVG with two axes: the driving forces F1..F3 of both (one plot),
and |F_rpsgen - F_MuJoCo| on a log scale. It prints the measured maximum relative difference
(per state max_i |dF_i| / max_i |F_i|, maximised over the trajectory) and exits with status 1
if it exceeds the test tolerance 1e-9. The SVG is reproducible (no date, fixed ids).

The SVG is a committed generated file: its first line names this command, and a comment holds
a fingerprint of what it shows (this script, the parameter file, the trajectory settings and
rpsgen's forces to 7 significant digits); test_mujoco.py fails when the fingerprint is stale.
"""

import argparse
import io
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rps3_mujoco as rm  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
FORCE_RTOL = 1e-9
COMMAND = ".venv/bin/python tests/python/verify_plot.py --rpsgen target/release/rpsgen --out docs/mujoco-verification.svg"
FINGERPRINT_TAG = "verify_plot fingerprint: "


def fingerprint(params_file: Path, t_end: float, dt: float, rpsgen_cols: dict) -> str:
    """What the picture depends on, hashed; rounding the forces to 7 significant digits keeps
    it independent of last-bit differences between machines."""
    import hashlib
    h = hashlib.sha256()
    h.update(Path(__file__).read_bytes())
    h.update(Path(params_file).read_bytes())
    h.update(f"{t_end!r} {dt!r}".encode())
    for name in ("t", "F1", "F2", "F3"):
        h.update(" ".join(f"{v:.7g}" for v in rpsgen_cols[name]).encode())
    return h.hexdigest()


def read_fingerprint(svg: Path):
    """The fingerprint recorded in a committed SVG, or None."""
    for line in svg.read_text(encoding="utf-8").splitlines()[:5]:
        if FINGERPRINT_TAG in line:
            return line.split(FINGERPRINT_TAG, 1)[1].split()[0]
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rpsgen", type=Path, default=rm.default_rpsgen(), help="the rpsgen binary")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "mujoco-verification.svg", help="SVG to write")
    ap.add_argument("--params", type=Path, default=None, help="parameter file (default: the paper's robot)")
    ap.add_argument("--t-end", type=float, default=20.0)
    ap.add_argument("--dt", type=float, default=0.01)
    args = ap.parse_args(argv)

    import matplotlib
    matplotlib.use("svg")
    import matplotlib.pyplot as plt

    params_file = args.params or REPO / "params" / "paper.toml"
    rpsgen_args = ["--paper", "--t-end", args.t_end, "--dt", args.dt]
    if args.params is not None:
        rpsgen_args = ["--params", args.params, *rpsgen_args]
    try:
        sim = rm.Rps3MuJoCo.from_file(params_file)
        with tempfile.TemporaryDirectory() as tmp:
            cols = rm.run_rpsgen_solve(args.rpsgen, rpsgen_args, tmp)
    except (rm.RpsgenError, rm.ParamError) as e:
        print(f"verify_plot: {e}", file=sys.stderr)
        return 2

    t = cols["t"]
    states = [rm.paper_state(x) for x in t]
    sols = rm.solve_many(sim, *(np.array([s[j] for s in states]) for j in range(3)))
    f_mj = np.array([s.force for s in sols])
    f_rg = np.column_stack([cols["F1"], cols["F2"], cols["F3"]])
    rel = rm.relative_force_error(f_rg, f_mj)
    absdiff = np.abs(f_rg - f_mj)
    worst_res = max(s.solve_residual for s in sols)
    worst_acc = max(s.acc_residual for s in sols)

    plt.rcParams["svg.hashsalt"] = "rpsgen-mujoco-verification"
    plt.rcParams["svg.fonttype"] = "none"
    fig, (ax_f, ax_d) = plt.subplots(2, 1, figsize=(8.0, 7.0), sharex=True,
                                     gridspec_kw={"height_ratios": [3, 2]})
    colours = ["tab:blue", "tab:orange", "tab:green"]
    for i in range(3):
        ax_f.plot(t, f_rg[:, i], color=colours[i], lw=2.2, label=f"F{i + 1} rpsgen")
    for i in range(3):
        ax_f.plot(t, f_mj[:, i], color="black", lw=0.9, ls=(0, (4, 3)), label="MuJoCo (F1, F2, F3)" if i == 0 else None)
    ax_f.set_ylabel("driving force (N)")
    ax_f.set_title("3-RPS driving forces on the paper trajectory: rpsgen vs MuJoCo "
                   f"{__import__('mujoco').__version__}\n"
                   f"max relative difference {rel.max():.1e} (test tolerance {FORCE_RTOL:.0e})", fontsize=10)
    lo, hi = min(f_rg.min(), f_mj.min()), max(f_rg.max(), f_mj.max())
    ax_f.set_ylim(lo - 0.05 * (hi - lo), hi + 0.2 * (hi - lo))  # room for the legend
    ax_f.legend(loc="upper center", fontsize=8, ncol=4)
    ax_f.grid(alpha=0.3)

    floor = np.finfo(float).eps * np.max(np.abs(f_rg))
    for i in range(3):
        # Exact zeros cannot be drawn on a log scale; they are shown at one ulp of the forces.
        ax_d.semilogy(t, np.maximum(absdiff[:, i], floor), color=colours[i], lw=0.8, label=f"|dF{i + 1}|")
    ax_d.axhline(FORCE_RTOL * np.max(np.abs(f_rg)), color="red", ls="--", lw=1.0,
                 label="tolerance: 1e-9 x max|F|")
    ax_d.set_ylabel("|F rpsgen - F MuJoCo| (N)")
    ax_d.set_xlabel("t (s)")
    ax_d.legend(loc="center right", fontsize=8, ncol=2)
    ax_d.grid(alpha=0.3, which="both")
    fig.text(0.01, 0.005, f"{len(t)} states; MuJoCo 12x12 solve: residual <= {worst_res:.1e}, "
             f"acceleration-level constraint residual <= {worst_acc:.1e} m/s^2", fontsize=7, color="0.35")
    fig.tight_layout(rect=(0, 0.02, 1, 1))

    buf = io.BytesIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    svg = buf.getvalue().decode("utf-8")
    svg = svg[svg.index("<svg"):]  # the XML declaration is optional; the first line names the command
    command = COMMAND + "".join(f" {flag} {value}" for flag, value, default in (
        ("--params", args.params, None), ("--t-end", args.t_end, 20.0), ("--dt", args.dt, 0.01)) if value != default)
    header = (f"<!-- Generated by `{command}`; do not edit. -->\n"
              f"<!-- {FINGERPRINT_TAG}{fingerprint(params_file, args.t_end, args.dt, cols)} -->\n"
              f"<!-- measured: {len(t)} states, max relative force difference {rel.max():.3e}, "
              f"max |dF| {absdiff.max():.3e} N -->\n")

    # Write beside the target, then rename: never a half-written SVG.
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=".verify_plot.", suffix=".svg", dir=args.out.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write((header + svg).encode("utf-8"))
        os.chmod(tmp_name, 0o644)
        os.replace(tmp_name, args.out)
    except BaseException:
        os.unlink(tmp_name)
        raise
    print(f"{args.out}: {len(t)} states, max relative force difference {rel.max():.3e}, "
          f"max |dF| {absdiff.max():.3e} N")
    return 0 if rel.max() <= FORCE_RTOL else 1


if __name__ == "__main__":
    sys.exit(main())
