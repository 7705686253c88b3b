"""Atomic writes and checkpoint loading."""
import pytest

from curiosity_rl.training.atomic import atomic_open, atomic_path, atomic_write_text
from curiosity_rl.training.checkpoint import CheckpointError, load_checkpoint, save_checkpoint


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temp(tmp_path):
    path = tmp_path / "sub" / "a.json"
    atomic_write_text(path, "old")
    with pytest.raises(RuntimeError):
        with atomic_open(path) as f:
            f.write("half")
            raise RuntimeError("killed")
    assert path.read_text() == "old" and sorted(p.name for p in path.parent.iterdir()) == ["a.json"]
    with atomic_path(tmp_path / "v.mp4", keep_suffix=True) as tmp:
        assert tmp.name == "v.tmp.mp4"
        tmp.write_bytes(b"x")
    assert (tmp_path / "v.mp4").read_bytes() == b"x" and not tmp.exists()


def test_load_checkpoint_checks_algorithm_and_env_only_when_given(tmp_path):
    path = tmp_path / "last.pt"
    save_checkpoint(path, {"algorithm": "trpo", "env": "Hopper-v5", "frames": 1, "iteration": 1, "modules": {},
                           "optimizers": {}, "rng": {}})
    assert load_checkpoint(path)["frames"] == 1
    assert load_checkpoint(path, algorithm="trpo", env="Hopper-v5")["iteration"] == 1
    with pytest.raises(CheckpointError, match="algorithm='trpo'"):
        load_checkpoint(path, algorithm="ppo")
    assert not (tmp_path / "last.pt.tmp").exists()
