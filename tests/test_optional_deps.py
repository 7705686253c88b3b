"""A missing optional dependency is one line naming the extra to install, exit 2 (no traceback)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# runs a script as __main__ with some modules made unimportable (sys.modules[name] = None)
_RUNNER = ("import runpy, sys; blocked, script, *argv = sys.argv[1:]; "
           "sys.modules.update({m: None for m in blocked.split(',')}); "
           "sys.argv = [script, *argv]; runpy.run_path(script, run_name='__main__')")


def _run(blocked: str, script: str, *argv: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    return subprocess.run([sys.executable, "-c", _RUNNER, blocked, str(ROOT / "scripts" / script), *argv],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("blocked, script, argv, needs, extra", [
    ("ray", "sweep.py", ["--grid", "seed=0", "--out", "sweep"], "ray", "experiments"),
    ("rliable", "report.py", ["."], "rliable", "experiments"),
    ("matplotlib", "report.py", ["."], "matplotlib", "experiments"),
    ("imageio", "evaluate.py", ["run", "--video", "out.mp4"], "imageio", "experiments"),
    ("imageio_ffmpeg", "evaluate.py", ["run", "--video", "out.mp4"], "imageio_ffmpeg", "experiments"),
    ("imageio", "train.py", ["logger.video_every_frames=1000", "output_dir=run"], "imageio", "experiments"),
    ("tensorboard", "train.py", ["logger.backend=tensorboard", "output_dir=run"], "tensorboard", "experiments"),
    ("wandb", "train.py", ["logger.backend=wandb", "output_dir=run"], "wandb", "wandb"),
])
def test_missing_optional_dependency(tmp_path, blocked, script, argv, needs, extra):
    proc = _run(blocked, script, *argv, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert f"'{needs}'" in lines[0] and f"pip install -e '.[{extra}]'" in lines[0], lines[0]
    assert sorted(os.listdir(tmp_path)) == [], "nothing written"
