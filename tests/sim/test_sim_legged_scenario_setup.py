"""How the legged scenarios are set up (issue 20): every joint has a posture task, and
``rd.sim.legged`` is reachable after a plain ``import robodyn`` without being imported by it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from robodyn.control import PostureTask

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_anymal_posture_task_covers_every_joint():
    from robodyn.sim import legged

    run = legged.anymal("stand", duration=0.01)
    model = run.system.model
    postures = [t.task for level in run.controller.hierarchy for t in level
                if isinstance(getattr(t, "task", None), PostureTask)]
    assert len(postures) == 1
    joints = postures[0].joints
    assert set(joints) == set(model.joint_names) and len(joints) == 12
    assert "LF_HAA" in joints                 # the one left out by joint_names[1:]


def _python(code: str) -> str:
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                       env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def test_sim_legged_is_an_attribute_after_import_robodyn():
    out = _python("import sys, robodyn as rd\n"
                  "print('robodyn.sim.legged' in sys.modules)\n"
                  "print(callable(rd.sim.legged.anymal), rd.sim.legged_gait.__name__)\n"
                  "print('legged' in dir(rd.sim))")
    assert out.splitlines() == ["False", "True robodyn.sim.legged_gait", "True"]


def test_unknown_sim_attribute_is_an_attribute_error():
    import robodyn as rd

    with pytest.raises(AttributeError, match="no attribute 'leged'"):
        rd.sim.leged
