"""The FMUs' other platforms (issue 18), against their linux64 binary:

- win64 under wine: a copy of each FMU without its linux64 binary gets FMPy's remoting
  (`fmpy.util.add_remoting(fmu, "linux64", "win64")`: a linux64 client library that starts
  the FMU's win64 DLL in FMPy's server under `wine64` and forwards every call over TCP). The
  inverse FMU's paper run (its DefaultExperiment) and the forward FMU's closed loop of
  examples/fmu/closed_loop.py (plant and controller both on the DLL) match the linux64
  results to 1e-12;
- sources/: `fmpy compile` (CMake and this machine's C compiler, from the archive's
  `<SourceFiles>`) builds a linux64 binary for a copy of the inverse FMU without binaries,
  and that FMU passes the golden run of test_fmu.py.

The darwin64 binary is checked structurally only (fmu/tests/binaries.rs): no macOS here.
wine comes from Debian's `wine64` package (.ci/run installs it).

Run: `.venv/bin/python -m pytest tests/python/test_fmu_platforms.py -rP`.
"""

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import add_remoting

from test_fmu import GOLDEN, INVERSE_OUTPUTS, assert_matches, load_csv

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "examples" / "fmu"))

import closed_loop  # noqa: E402

#: win64 (under wine) against linux64: relative to the column's largest magnitude.
WINE_TOL = 1e-12
#: The closed loop's length under wine (every step is a few calls over TCP to each FMU).
CLOSED_LOOP_T_END = 2.0


def copy_without(fmu: Path, dest: Path, prefixes) -> Path:
    """A copy of the archive `fmu` without the entries starting with one of `prefixes`."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as out:
        for item in src.infolist():
            if not item.filename.startswith(tuple(prefixes)):
                out.writestr(item, src.read(item.filename))
    return dest


@pytest.fixture(scope="session")
def wine(tmp_path_factory):
    """An environment in which FMPy's remoting client finds `wine64` (Debian's wine64 package
    puts it in /usr/lib/wine, off the PATH) with a wine prefix of this test session."""
    path = os.environ.get("PATH", "")
    if shutil.which("wine64") is None and Path("/usr/lib/wine/wine64").is_file():
        path = f"{path}:/usr/lib/wine"
    assert shutil.which("wine64", path=path), "wine64 is needed (Debian: apt-get install wine64, as .ci/run does)"
    saved = {k: os.environ.get(k) for k in ("PATH", "WINEPREFIX", "WINEDEBUG")}
    os.environ["PATH"] = path
    os.environ["WINEPREFIX"] = str(tmp_path_factory.mktemp("wineprefix"))
    os.environ["WINEDEBUG"] = "-all"
    # Create the prefix up front, so that no FMU call waits for it.
    subprocess.run(["wine64", "wineboot", "--init"], check=True, capture_output=True, timeout=600)
    yield
    subprocess.run(["wineserver", "-k"], check=False, capture_output=True)
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


@pytest.fixture(scope="session")
def remoted_fmus(fmu_dist, wine, tmp_path_factory) -> dict:
    """Both FMUs with their win64 DLL behind FMPy's linux64 remoting client, in one folder
    under their own names (as closed_loop.py expects)."""
    folder = tmp_path_factory.mktemp("remoted")
    out = {}
    for kind, fmu in fmu_dist.items():
        with zipfile.ZipFile(fmu) as z:
            assert any(n.startswith("binaries/win64/") and n.endswith(".dll") for n in z.namelist()), f"{fmu} has no win64 DLL"
        dest = copy_without(fmu, folder / Path(fmu).name, ["binaries/linux64/", "binaries/darwin64/"])
        add_remoting(str(dest), "linux64", "win64")
        with zipfile.ZipFile(dest) as z:
            names = z.namelist()
        assert any(n.startswith("binaries/win64/server_tcp") for n in names), names
        out[kind] = dest
    return out


def max_rel_diff(a, b, names) -> float:
    worst = 0.0
    for n in names:
        x, y = np.asarray(a[n], dtype=float), np.asarray(b[n], dtype=float)
        scale = max(np.max(np.abs(y)), 1e-300)
        worst = max(worst, float(np.max(np.abs(x - y)) / scale))
    return worst


def test_win64_under_wine_runs_the_inverse_paper_trajectory_like_linux64(fmu_dist, remoted_fmus):
    linux = simulate_fmu(str(fmu_dist["inverse"]))
    win = simulate_fmu(str(remoted_fmus["inverse"]))
    assert len(win) == len(linux) > 500
    np.testing.assert_array_equal(win["time"], linux["time"])
    worst = max_rel_diff(win, linux, INVERSE_OUTPUTS)
    bitwise = all(np.array_equal(win[n], linux[n]) for n in INVERSE_OUTPUTS)
    print(f"inverse FMU, win64 under wine vs linux64 ({len(win)} rows): max rel. diff {worst:.3e}, "
          f"bit for bit: {bitwise}")
    assert worst <= WINE_TOL


def test_win64_under_wine_closes_the_loop_like_linux64(fmu_dist, remoted_fmus):
    t_lin, e_lin, stop_lin = closed_loop.run(Path(fmu_dist["forward"]).parent, CLOSED_LOOP_T_END, "closed")
    t_win, e_win, stop_win = closed_loop.run(Path(remoted_fmus["forward"]).parent, CLOSED_LOOP_T_END, "closed")
    assert stop_lin is None and stop_win is None
    np.testing.assert_array_equal(t_win, t_lin)
    assert len(t_win) == int(round(CLOSED_LOOP_T_END / closed_loop.STEP))
    # The tracking errors |q_ref - q| are the plant's positions up to the common reference.
    diff = float(np.max(np.abs(e_win - e_lin)))
    print(f"closed loop over {CLOSED_LOOP_T_END} s, win64 under wine vs linux64: max |diff| of the "
          f"positions {diff:.3e} (tracking error {e_lin.max():.3e}); bit for bit: {np.array_equal(e_win, e_lin)}")
    assert diff <= WINE_TOL


def test_fmpy_compile_builds_a_binary_from_sources_that_passes_the_golden_run(fmu_dist, tmp_path):
    fmu = copy_without(fmu_dist["inverse"], tmp_path / "RPS3InverseDynamics.fmu", ["binaries/"])
    # `fmpy compile` runs CMake (PyPI's cmake, a dependency of FMPy, in this venv's bin).
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ.get('PATH', '')}")
    fmpy_cli = [sys.executable, "-c", "import sys; from fmpy.cli import main; sys.exit(main())"]
    run = subprocess.run(fmpy_cli + ["compile", str(fmu)], env=env, capture_output=True, text=True)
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
