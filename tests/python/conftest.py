"""Shared fixtures of the FMU tests (test_fmu*.py).

The FMUs come from $RPS3_DIST (the distribution folder `cargo xtask dist` writes, holding
fmu/RPS3InverseDynamics.fmu and fmu/RPS3ForwardDynamics.fmu; a folder with the two FMUs
directly inside is accepted too). Without $RPS3_DIST they are built
into a temporary folder with `cargo run --release -p rps3-fmu --example package`, so that
`pytest tests/python` also works on its own. A $RPS3_DIST without the FMUs is a failure.

`rpsgen` is $RPSGEN, or target/release/rpsgen built with `cargo build --release -p rpsgen`.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
FMU_NAMES = {"inverse": "RPS3InverseDynamics.fmu", "forward": "RPS3ForwardDynamics.fmu"}


def _cargo_target_dir() -> Path:
    meta = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=REPO, check=True, capture_output=True, text=True,
    )
    return Path(json.loads(meta.stdout)["target_directory"])


@pytest.fixture(scope="session")
def fmu_dist(tmp_path_factory) -> dict:
    """Paths of the two FMUs, by kind ("inverse", "forward")."""
    dist = os.environ.get("RPS3_DIST")
    if dist:
        folder = Path(dist)
        if (folder / "fmu").is_dir():
            folder = folder / "fmu"
    else:
        folder = tmp_path_factory.mktemp("dist")
        subprocess.run(
            ["cargo", "run", "--quiet", "--release", "-p", "rps3-fmu", "--example", "package", "--", "--out", str(folder)],
            cwd=REPO, check=True,
        )
    paths = {kind: folder / name for kind, name in FMU_NAMES.items()}
    missing = [str(p) for p in paths.values() if not p.is_file()]
    assert not missing, f"FMUs missing (RPS3_DIST={dist!r}): {', '.join(missing)}; run `cargo xtask dist`"
    return paths


@pytest.fixture(scope="session")
def rpsgen() -> Path:
    """The rpsgen binary (reference solver behind `rpsgen solve`)."""
    given = os.environ.get("RPSGEN")
    if given:
        path = Path(given)
    else:
        subprocess.run(["cargo", "build", "--quiet", "--release", "-p", "rpsgen"], cwd=REPO, check=True)
        path = _cargo_target_dir() / "release" / "rpsgen"
    assert path.is_file(), f"rpsgen not found at {path} (RPSGEN={given!r})"
    return path


#: The paper robot with a [hydraulics] table (MODEL.md section 12), for the FMUs' hydraulic
#: outputs and parameters (the distribution's FMUs are built for the paper robot, which has none).
HYDRAULICS_TABLE = """
[hydraulics]
bore_diameter = 0.125
rod_diameter = 0.07
return_pressure = 3e5
supply_pressure = 2.1e7
"""


@pytest.fixture(scope="session")
def hydraulic_params(tmp_path_factory) -> Path:
    """params/paper.toml with the [hydraulics] table above."""
    path = tmp_path_factory.mktemp("hydraulics") / "paper_hydraulics.toml"
    path.write_text((REPO / "params" / "paper.toml").read_text() + HYDRAULICS_TABLE)
    return path


@pytest.fixture(scope="session")
def hydraulic_fmus(fmu_dist, hydraulic_params, tmp_path_factory) -> dict:
    """Both FMUs built for the hydraulic robot, around the binaries of the distribution's FMUs
    (`cargo run -p rps3-fmu --example package -- --params ... --binaries-from ...`)."""
    folder = tmp_path_factory.mktemp("hydraulic_fmus")
    subprocess.run(
        ["cargo", "run", "--quiet", "--release", "-p", "rps3-fmu", "--example", "package", "--",
         "--out", str(folder), "--params", str(hydraulic_params), "--binaries-from", str(fmu_dist["inverse"])],
        cwd=REPO, check=True,
    )
    return {kind: folder / name for kind, name in FMU_NAMES.items()}


_LIVE_LOGGER = []


@pytest.fixture(autouse=True)
def _fmpy_logger_proxy():
    """Keeps FMPy's native logger proxy pointing at a live logger.

    fmpy.logging.addLoggerProxy (FMPy 0.3) keeps one global pointer to the Python logger of
    the last callbacks it was given. simulate_fmu(logger=...) points it at a closure that is
    freed when the call returns; a later FMU on FMPy's default callbacks that logs (an
    FMU2Slave made without callbacks, as examples/fmu/closed_loop.py makes them) then calls
    freed memory and the interpreter crashes. After each test the proxy is pointed back at
    FMPy's own printing logger, kept alive here."""
    yield
    from ctypes import byref

    from fmpy import fmi2
    from fmpy.logging import addLoggerProxy

    callbacks = fmi2.fmi2CallbackFunctions()
    callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(fmi2.printLogMessage)
    addLoggerProxy(byref(callbacks))
    _LIVE_LOGGER[:] = [callbacks]
