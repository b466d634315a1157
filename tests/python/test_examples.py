"""examples/fmu/closed_loop.py run as the README shows it: the forward FMU under computed-
torque control tracks the paper trajectory, the feedforward alone diverges (the robot is
open-loop unstable) until the plant's step is discarded at the workspace's edge, and the
picture docs/closed-loop-fmu.svg shows the numbers a fresh run measures."""

import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "examples" / "fmu"))

import closed_loop  # noqa: E402


def test_closed_loop_tracks_open_loop_diverges_and_the_picture_is_current(fmu_dist):
    fmus = Path(fmu_dist["forward"]).parent
    results = {mode: closed_loop.run(fmus, 20.0, mode) for mode in ("closed", "open", "heavy")}
    t, e, stopped = results["closed"]
    assert stopped is None and len(t) == 20000
    assert e.max(axis=0).max() < 1e-4, e.max(axis=0)
    print(f"closed loop: max error z {e[:, 0].max():.3e} m, beta {e[:, 1].max():.3e}, gamma {e[:, 2].max():.3e} rad")
    t, e, stopped = results["open"]
    assert stopped is not None and stopped < 20.0, "the open loop did not diverge"
    assert e.max() > 1e-2 and e[-1].max() > 100 * e[len(e) // 2].max(), "the error does not grow"
    print(f"open loop: left the workspace at t = {stopped:.3f} s with an error of {e[-1].max():.3e}")
    t, e, stopped = results["heavy"]
    assert stopped is None and e[:, 0].max() < 1e-2 and e[:, 1:].max() < 1e-4
    # The committed picture: well-formed, and measured as now (to 1e-6, for other libms).
    svg = REPO / "docs" / "closed-loop-fmu.svg"
    text = svg.read_text(encoding="utf-8")
    ET.fromstring(text[text.index("<svg"):])
    stale = f"{svg} is stale: run `{closed_loop.COMMAND}` and commit"
    measured = text.splitlines()[1]
    for mode, (_, e, stopped) in results.items():
        m = re.search(mode + r": \[([^\]]+)\] stopped ([^;\s]+)", measured)
        assert m, stale
        committed = [float(x) for x in m.group(1).split(",")]
        for c, f in zip(committed, e.max(axis=0)):
            assert abs(c - f) <= 1e-6 * abs(f), stale
        assert (m.group(2) == "None") == (stopped is None), stale
