"""The FMUs' other platforms (issue 18), against their linux64 binary:

- win64 under wine: tests/python/fmu_driver.c, a minimal FMI 2.0 co-simulation importer, is
  compiled twice with zig cc (PyPI's ziglang, in the venv): for x86_64-windows-gnu, run with
  `wine64` against the FMUs' binaries/win64 DLLs (LoadLibraryA), and for x86_64-linux-gnu, run
  natively against their binaries/linux64 libraries (dlopen). Both get exactly the same calls
  with the same arguments (numbers in and out as raw doubles, no text on the way):
  - the inverse FMU's paper run, its DefaultExperiment (0 to 20 s) at the communication points
    of FMPy's `simulate_fmu` every DefaultExperiment stepSize (0.01 s); the linux64 driver's outputs equal FMPy's on linux64 bit for bit (so
    the driver does what FMPy does), and win64's equal linux64's to 1e-12, relative to the
    largest magnitude of the outputs of the same unit;
  - the forward FMU's closed loop of examples/fmu/closed_loop.py (plant: the forward FMU,
    controller: the inverse FMU with trajectory = 0, both the same platform's binary); the
    linux64 driver's tracking errors equal closed_loop.run's bit for bit, and win64's states
    and forces equal linux64's to 1e-12, relative to the largest magnitude of the positions,
    the velocities or the forces.
  The two differ by a few units in the last place (wine's UCRT sin/cos are not glibc's):
  the tests print the largest absolute and relative differences and whether they are equal.
  FMPy's own wine remoting (`fmpy.util.add_remoting(fmu, "linux64", "win64")`) cannot run
  these checks with FMPy 0.3.x: its win64 server exits about 0.5 s after it starts ("Lock
  file ... open. Exiting.": it polls the client's lock file with CreateFileA and an exclusive
  share mode, which the client's POSIX fcntl lock does not prevent under wine), after which the
  client's next call waits forever; and every server listens on the fixed TCP port 8080 and
  holds one instance, so two remoted FMUs in one process (the closed loop) talk to one server.
- sources/: `fmpy compile` (CMake and this machine's C compiler, from the archive's
  `<SourceFiles>`) builds a linux64 binary for a copy of the inverse FMU without binaries,
  and that FMU passes the golden run of test_fmu.py.

The darwin64 binary is checked structurally only (fmu/tests/binaries.rs): no macOS here.
wine comes from Debian's `wine64` package (/usr/lib/wine/wine64 and wineserver; .ci/run
installs it). The wine prefix is a fresh temporary folder of the test session, initialised
with `wineboot --init` without a display; its wineserver and every process in it are ended at
teardown (`wineserver -k`), and the prefix is deleted.

Run: `.venv/bin/python -m pytest tests/python/test_fmu_platforms.py -rP`.
"""

import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.parse
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from test_fmu import GOLDEN, INVERSE_OUTPUTS, assert_matches, load_csv

REPO = Path(__file__).resolve().parents[2]
DRIVER = Path(__file__).resolve().parent / "fmu_driver.c"
sys.path.insert(0, str(REPO / "examples" / "fmu"))

import closed_loop  # noqa: E402

#: win64 (under wine) against linux64.
WINE_TOL = 1e-12
#: The closed loop's length (1 ms steps, both FMUs in the driver's process).
CLOSED_LOOP_T_END = 5.0
#: Limits of the wine steps: creating a prefix, and one run of the driver.
WINEBOOT_TIMEOUT = 300
RUN_TIMEOUT = 300
STATES = closed_loop.STATE[:6]


def copy_without(fmu: Path, dest: Path, prefixes) -> Path:
    """A copy of the archive `fmu` without the entries starting with one of `prefixes`."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as out:
        for item in src.infolist():
            if not item.filename.startswith(tuple(prefixes)):
                out.writestr(item, src.read(item.filename))
    return dest


def wine_tool(name: str) -> str:
    """Debian's wine64 package puts wine64 and wineserver in /usr/lib/wine, off the PATH."""
    for folder in ("/usr/lib/wine", "/usr/lib64/wine", "/opt/wine-stable/bin"):
        if os.access(f"{folder}/{name}", os.X_OK):
            return f"{folder}/{name}"
    found = shutil.which(name)
    assert found, f"{name} is needed (Debian: apt-get install wine64, as .ci/run does)"
    return found


@pytest.fixture(scope="session")
def wine(tmp_path_factory):
    """The environment of wine64 runs: a fresh prefix of this session with one persistent
    wineserver, no display, wine's error messages only, no Mono/Gecko installers, no menu
    builder. Yields a function running a command under wine64 in that prefix."""
    wine64, wineserver = wine_tool("wine64"), wine_tool("wineserver")
    prefix = tmp_path_factory.mktemp("wineprefix")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "WINEARCH")}
    # WINEDEBUG: wine's own error messages stay on (they are the diagnosis when a run fails);
    # its fixme and trace channels are off.
    env.update(WINEPREFIX=str(prefix), WINEDEBUG="fixme-all", WINEDLLOVERRIDES="mscoree,mshtml=;winemenubuilder.exe=d",
               WINESERVER=wineserver)

    def kill_server():
        subprocess.run([wineserver, "-k"], env=env, capture_output=True, timeout=60, check=False)
        subprocess.run([wineserver, "-w"], env=env, capture_output=True, timeout=60, check=False)

    def run(args, cwd, timeout=RUN_TIMEOUT):
        # Output to files, not pipes: wine's own background processes (services.exe,
        # explorer.exe, which live as long as the persistent server) inherit the first run's
        # handles, and a pipe they hold open would keep `subprocess.run` waiting to the timeout.
        with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
            try:
                done = subprocess.run([wine64, *args], env=env, cwd=cwd, stdout=out, stderr=err, timeout=timeout,
                                      stdin=subprocess.DEVNULL)
            except subprocess.TimeoutExpired:
                kill_server()
                raise
            out.seek(0)
            err.seek(0)
            return subprocess.CompletedProcess(done.args, done.returncode, out.read().decode(errors="replace"),
                                               err.read().decode(errors="replace"))

    try:
        start = time.monotonic()
        boot = run(["wineboot", "--init"], cwd=prefix, timeout=WINEBOOT_TIMEOUT)
        assert boot.returncode == 0, f"wineboot --init failed ({boot.returncode}): {boot.stdout}{boot.stderr}"
        # The drive the driver's paths use (wine maps Z: to / in every new prefix).
        assert os.readlink(prefix / "dosdevices" / "z:") == "/", "the wine prefix has no Z: drive for /"
        # One wineserver for the whole session, persistent until teardown: by default it exits
        # 3 s after its last process, and a wine64 started while it shuts down can fail
        # (a CI run saw the second driver exit with status 1 and no output, between two runs
        # a few seconds apart).
        subprocess.run([wineserver, "-k"], env=env, capture_output=True, timeout=60, check=False)
        subprocess.run([wineserver, "-w"], env=env, capture_output=True, timeout=60, check=False)
        # (No pipes: the server detaches, and would hold them open.)
        server = subprocess.run([wineserver, "-p"], env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, timeout=60)
        assert server.returncode == 0, f"wineserver -p failed ({server.returncode})"
        print(f"wine prefix {prefix} created in {time.monotonic() - start:.1f} s")
        yield run
    finally:
        kill_server()
        # A prefix is about 700 MB; pytest would keep the last three sessions' folders.
        shutil.rmtree(prefix, ignore_errors=True)


def dos_path(path: Path) -> str:
    """`path` as wine sees it: on drive Z:, which wine maps to /."""
    return "Z:" + str(Path(path).resolve()).replace("/", "\\")


def dos_uri(path: Path) -> str:
    """The file: URI of `path` for a Windows binary under wine (file:///Z:/...)."""
    return "file:///Z:" + urllib.parse.quote(str(Path(path).resolve()))


def zig_cc(target: str, out: Path, *extra) -> Path:
    cmd = [sys.executable, "-m", "ziglang", "cc", "-target", target, "-std=c99", "-O2", "-ffp-contract=off",
           "-pedantic", "-Wall", "-Wextra", "-Werror", str(DRIVER), "-o", str(out), *extra]
    # The first build of a target's C library takes a minute or two on a fresh machine.
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, f"{' '.join(cmd)}:\n{run.stdout}{run.stderr}"
    return out


@pytest.fixture(scope="session")
def drivers(tmp_path_factory) -> dict:
    """fmu_driver.c compiled for both platforms with the same compiler and flags."""
    folder = tmp_path_factory.mktemp("driver")
    return {
        "win64": zig_cc("x86_64-windows-gnu", folder / "fmu_driver.exe"),
        "linux64": zig_cc("x86_64-linux-gnu", folder / "fmu_driver", "-ldl"),
    }


class Unpacked:
    """An FMU extracted into a folder: its model description, GUID, binaries and resources."""

    def __init__(self, fmu: Path, folder: Path):
        folder.mkdir(parents=True)
        with zipfile.ZipFile(fmu) as z:
            z.extractall(folder)
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.unit = {v.name: v.unit for v in self.md.modelVariables}
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]
        ident = self.md.coSimulation.modelIdentifier
        self.binary = {"linux64": folder / "binaries" / "linux64" / f"{ident}.so",
                       "win64": folder / "binaries" / "win64" / f"{ident}.dll"}
        for platform, path in self.binary.items():
            assert path.is_file(), f"{fmu} has no {platform} binary {path.name}"
        self.resources = folder / "resources"

    def args(self, platform: str) -> list:
        """Library, GUID and resource URI as the driver of `platform` takes them."""
        if platform == "win64":
            return [dos_path(self.binary["win64"]), self.md.guid, dos_uri(self.resources)]
        return [str(self.binary["linux64"]), self.md.guid, self.resources.resolve().as_uri()]

    def vrs(self, names) -> str:
        return ",".join(str(self.vr[n]) for n in names)


@pytest.fixture(scope="session")
def unpacked(fmu_dist, tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("unpacked")
    return {kind: Unpacked(Path(fmu), folder / kind) for kind, fmu in fmu_dist.items()}


def run_driver(drivers, wine, platform: str, args: list, cwd: Path) -> float:
    """Runs the driver of `platform` (win64: under wine64); returns its wall time."""
    start = time.monotonic()
    if platform == "win64":
        run = wine([str(drivers["win64"]), *args], cwd=cwd)
    else:
        run = subprocess.run([str(drivers["linux64"]), *args], cwd=cwd, capture_output=True, text=True,
                             timeout=RUN_TIMEOUT, stdin=subprocess.DEVNULL)
    assert run.returncode == 0, f"{platform} driver failed ({run.returncode}):\n{run.stdout}{run.stderr}"
    return time.monotonic() - start


def report(what: str, win: np.ndarray, lin: np.ndarray, scale: np.ndarray) -> float:
    """Prints and returns the largest difference of win64 against linux64, relative to
    `scale` (one per column)."""
    diff = np.abs(win - lin)
    rel = float(np.max(diff / np.maximum(scale, 1e-300)))
    equal = int(np.sum(win == lin))
    print(f"{what}: win64 under wine vs linux64: max abs diff {float(diff.max()):.3e}, max rel diff {rel:.3e}; "
          f"{equal} of {win.size} values bit for bit equal")
    return rel


def test_win64_under_wine_runs_the_inverse_paper_trajectory_like_linux64(fmu_dist, unpacked, drivers, wine,
                                                                        tmp_path):
    fmu = unpacked["inverse"]
    names = fmu.outputs
    assert set(INVERSE_OUTPUTS) <= set(names) and len(names) > 40, names
    linux = simulate_fmu(str(fmu_dist["inverse"]), output=names,
                         output_interval=float(fmu.md.defaultExperiment.stepSize))
    times = np.asarray(linux["time"], dtype="<f8")
    assert len(times) > 500
    times.tofile(tmp_path / "times.bin")
    out, elapsed = {}, {}
    for platform in ("linux64", "win64"):
        args = ["inverse", *fmu.args(platform), "times.bin", f"{platform}.bin", fmu.vrs(names)]
        elapsed[platform] = run_driver(drivers, wine, platform, args, tmp_path)
        out[platform] = np.fromfile(tmp_path / f"{platform}.bin", dtype="<f8").reshape(len(times), len(names))
    fmpy_linux = np.column_stack([np.asarray(linux[n], dtype=float) for n in names])
    # The driver calls the FMU as FMPy does: identical results on linux64.
    assert np.array_equal(out["linux64"], fmpy_linux), "the linux64 driver differs from FMPy's simulate_fmu"
    # Scale: the largest magnitude of all outputs of the same unit (nR1x, the moment of leg 1
    # about its own revolute axis, is zero but for rounding, 1e-13 N.m).
    by_unit = {}
    for j, n in enumerate(names):
        by_unit[fmu.unit[n]] = max(by_unit.get(fmu.unit[n], 0.0), float(np.max(np.abs(out["linux64"][:, j]))))
    scale = np.array([by_unit[fmu.unit[n]] for n in names])
    worst = report(f"inverse FMU paper run, {len(names)} outputs x {len(times)} rows "
                   f"(linux64 {elapsed['linux64']:.2f} s, wine {elapsed['win64']:.2f} s)",
                   out["win64"], out["linux64"], scale)
    assert worst <= WINE_TOL


def test_win64_under_wine_closes_the_loop_like_linux64(fmu_dist, unpacked, drivers, wine, tmp_path):
    plant, ctrl = unpacked["forward"], unpacked["inverse"]
    steps = int(round(CLOSED_LOOP_T_END / closed_loop.STEP))
    refs = [closed_loop.reference(k * closed_loop.STEP) for k in range(steps)]
    q0, qd0, _ = refs[0]
    header = [closed_loop.STEP, closed_loop.KP, closed_loop.KD, float(steps), *q0, *qd0]
    np.concatenate([np.array(header), np.concatenate([np.concatenate(r) for r in refs])]).astype("<f8").tofile(
        tmp_path / "reference.bin")
    vrs = ",".join([plant.vrs([f"{n}_start" for n in STATES]), plant.vrs(STATES), plant.vrs(["F1", "F2", "F3"]),
                    ctrl.vrs(["trajectory"]), ctrl.vrs(closed_loop.STATE), ctrl.vrs(["F1", "F2", "F3"])])
    out, elapsed = {}, {}
    for platform in ("linux64", "win64"):
        args = ["closed", *plant.args(platform), *ctrl.args(platform), "reference.bin", f"{platform}.bin", vrs]
        elapsed[platform] = run_driver(drivers, wine, platform, args, tmp_path)
        out[platform] = np.fromfile(tmp_path / f"{platform}.bin", dtype="<f8").reshape(-1, 9)
        assert out[platform].shape[0] == steps, f"{platform}: the loop stopped after {out[platform].shape[0]} steps"
    # The driver's loop is closed_loop.py's: the same tracking errors on linux64, bit for bit.
    t_lin, e_lin, stop_lin = closed_loop.run(Path(fmu_dist["forward"]).parent, CLOSED_LOOP_T_END, "closed")
    assert stop_lin is None and len(t_lin) == steps
    q_ref = np.array([r[0] for r in refs])
    assert np.array_equal(np.abs(q_ref - out["linux64"][:, :3]), e_lin), "the linux64 driver differs from closed_loop.py"
    assert e_lin.max() < 1e-5  # it tracks
    # Scale: the largest magnitude of the column's group (positions, velocities, forces): zd is
    # zero but for the tracking error (2e-7 m/s), the paper trajectory's z being constant.
    group = np.max(np.abs(out["linux64"]), axis=0).reshape(3, 3).max(axis=1)
    scale = np.repeat(group, 3)
    worst = report(f"closed loop over {CLOSED_LOOP_T_END} s ({steps} steps of both FMUs; states z..gammad and "
                   f"forces F1..F3; linux64 {elapsed['linux64']:.2f} s, wine {elapsed['win64']:.2f} s)",
                   out["win64"], out["linux64"], scale)
    e_win = np.abs(q_ref - out["win64"][:, :3])
    print(f"  tracking error: linux64 {e_lin.max():.3e}, win64 {e_win.max():.3e}; max |diff| of the positions "
          f"{float(np.max(np.abs(out['win64'][:, :3] - out['linux64'][:, :3]))):.3e}")
    assert worst <= WINE_TOL


def test_fmpy_compile_builds_a_binary_from_sources_that_passes_the_golden_run(fmu_dist, tmp_path):
    fmu = copy_without(fmu_dist["inverse"], tmp_path / "RPS3InverseDynamics.fmu", ["binaries/"])
    # `fmpy compile` runs CMake (PyPI's cmake, a dependency of FMPy, in this venv's bin).
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ.get('PATH', '')}")
    fmpy_cli = [sys.executable, "-c", "import sys; from fmpy.cli import main; sys.exit(main())"]
    run = subprocess.run(fmpy_cli + ["compile", str(fmu)], env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    with zipfile.ZipFile(fmu) as z:
        built = [n for n in z.namelist() if n.startswith("binaries/")]
    assert "binaries/linux64/RPS3InverseDynamics.so" in built, built
    golden = load_csv(GOLDEN / "paper_trajectory.csv")
    dt = float(golden["t"][1] - golden["t"][0])
    res = simulate_fmu(str(fmu), output_interval=dt)
    assert len(res) == len(golden["t"])
    worst = assert_matches(res, golden, INVERSE_OUTPUTS, slice(None), slice(None), "compiled from sources/")
    print(f"inverse FMU compiled by `fmpy compile` vs golden paper trajectory ({len(res)} rows): max rel. diff {worst:.3e}")
