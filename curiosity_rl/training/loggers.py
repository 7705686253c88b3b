"""Run logging beyond metrics.csv: TensorBoard / W&B (offline) through TorchRL's loggers, and
episode videos rendered with MuJoCo's off-screen renderer.

``logger.backend`` picks where each metrics row goes besides ``metrics.csv`` (which is always
written by :class:`~curiosity_rl.training.metrics.MetricsWriter`):

* ``"none"``: nowhere else (``"csv"``, the old name, is read as ``"none"`` by the config);
* ``"tensorboard"``: :class:`torchrl.record.loggers.TensorboardLogger` in ``RUN_DIR/tensorboard``;
* ``"wandb"``: :class:`torchrl.record.loggers.WandbLogger` in offline mode, files in
  ``RUN_DIR/wandb`` (``wandb sync`` uploads them later).

Every numeric column of a row is logged as a scalar ``train/<column>`` at ``step = frames``.

With ``logger.video_every_frames = N`` the loop records one deterministic episode every N
collected frames (and at the end of the run) to ``RUN_DIR/videos/frames_<F>.mp4``, on a
separate env seeded per video, so the evaluation results do not depend on it. The video is
also sent to TensorBoard / W&B when ``moviepy`` (which their video encoders need) is
installed. Rendering is headless: set ``MUJOCO_GL=egl`` (or ``osmesa``) before MuJoCo is
imported; software EGL renders a 320x240 frame in ~0.05 s on these machines, so a 1000-step
episode costs about a minute.

Examples:
    >>> from curiosity_rl.training.config import EnvConfig
    >>> from curiosity_rl.envs import make_eval_env
    >>> env = make_eval_env(EnvConfig(name="InvertedPendulum-v5", max_episode_steps=5), seed=0)
    >>> ep = record_episode(lambda td: td.set("action", env.action_spec.zero()), env, width=64, height=48)
    >>> ep.frames.shape, ep.length
    ((6, 48, 64, 3), 5)
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type, step_mdp

from curiosity_rl.training.atomic import atomic_path

__all__ = ["RunLogger", "Episode", "record_episode", "write_mp4", "env_fps",
           "VIDEO_WIDTH", "VIDEO_HEIGHT"]

VIDEO_WIDTH, VIDEO_HEIGHT = 320, 240
_VIDEO_SEED_OFFSET = 2_000_029  # videos never share the training or evaluation env's seeds


# --------------------------------------------------------------------------- rendering
class _GymRenderer:
    """``mujoco.Renderer`` on a gymnasium MuJoCo env's model/data with its default camera."""

    def __init__(self, unwrapped, width: int, height: int):
        import mujoco

        self.mujoco, self.env = mujoco, unwrapped
        model = unwrapped.model
        # the offscreen framebuffer must hold the frame; enlarge it if the model's is smaller
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        cam = mujoco.MjvCamera()
        mujoco.mjv_defaultFreeCamera(model, cam)
        cam_cfg = getattr(getattr(unwrapped, "mujoco_renderer", None), "default_cam_config", None) or {}
        for key, value in cam_cfg.items():
            if isinstance(value, np.ndarray) or isinstance(value, (list, tuple)):
                getattr(cam, key)[:] = value
            else:
                setattr(cam, key, value)
        if cam_cfg.get("trackbodyid", -1) >= 0:  # follow the agent (Hopper, Walker2d, ...)
            cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.cam = cam

    def __call__(self) -> np.ndarray:
        self.renderer.update_scene(self.env.data, camera=self.cam)
        return self.renderer.render().copy()

    def close(self) -> None:
        self.renderer.close()


class _DMCRenderer:
    def __init__(self, dm_env, width: int, height: int):
        self.physics, self.width, self.height = dm_env.physics, width, height

    def __call__(self) -> np.ndarray:
        return np.asarray(self.physics.render(height=self.height, width=self.width, camera_id=0))

    def close(self) -> None:
        pass


def _make_renderer(env, width: int, height: int):
    base = getattr(env, "base_env", env)
    inner = getattr(base, "_env", None)
    if inner is not None and hasattr(inner, "physics"):  # dm-control Environment
        return _DMCRenderer(inner, width, height)
    unwrapped = getattr(inner, "unwrapped", None)
    if unwrapped is not None and hasattr(unwrapped, "model") and hasattr(unwrapped, "data"):
        return _GymRenderer(unwrapped, width, height)
    raise TypeError(f"cannot render {type(base).__name__}: expected a gymnasium MuJoCo or a dm-control env "
                    "(a single, un-batched env such as make_eval_env returns)")


def env_fps(env) -> float:
    """Real-time frame rate of an env's steps (gymnasium ``1/dt``, dm-control ``1/control_timestep``)."""
    base = getattr(env, "base_env", env)
    inner = getattr(base, "_env", None)
    try:
        if hasattr(inner, "physics"):
            return 1.0 / float(inner.control_timestep())
        return 1.0 / float(inner.unwrapped.dt)
    except Exception:  # noqa: BLE001 - any env without a timestep: a sensible default
        return 30.0


@dataclass
class Episode:
    frames: np.ndarray  # (length + 1, H, W, 3) uint8: the reset state, then one frame per step
    episode_return: float  # sum of the extrinsic reward
    length: int  # environment steps
    fps: float


@torch.no_grad()
def record_episode(policy, env, max_steps: int = 100_000, width: int = VIDEO_WIDTH,
                   height: int = VIDEO_HEIGHT) -> Episode:
    """Run one episode with the policy's deterministic action and render every state.

    ``env`` is a single env (:func:`curiosity_rl.envs.make_eval_env`); the return is the sum
    of ``("next", "reward")``, as in :func:`curiosity_rl.training.evaluation.evaluate`, so the
    same seed gives the same return as the evaluation's first episode.
    """
    renderer = _make_renderer(env, width, height)
    frames, total, steps = [], 0.0, 0
    try:
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            td = env.reset()
            frames.append(renderer())
            while steps < max_steps:
                td = env.step(policy(td))
                steps += 1
                total += float(td.get(("next", "reward")).sum())
                frames.append(renderer())
                if bool(td.get(("next", "done")).any()):
                    break
                td = step_mdp(td)
    finally:
        renderer.close()
    return Episode(np.stack(frames), total, steps, env_fps(env))


def write_mp4(path: str | os.PathLike, frames: np.ndarray, fps: float) -> Path:
    """Encode ``(T, H, W, 3)`` uint8 frames as H.264 MP4 (ffmpeg from ``imageio-ffmpeg``)."""
    import imageio.v2 as imageio

    path = Path(path)
    # macro_block_size=1: no resizing of frame sizes that are not multiples of 16
    with atomic_path(path, keep_suffix=True) as tmp, imageio.get_writer(
            tmp, format="FFMPEG", fps=max(1.0, float(fps)), codec="libx264", pixelformat="yuv420p",
            macro_block_size=1, quality=7) as writer:
        for frame in frames:
            writer.append_data(np.ascontiguousarray(frame))
    return path


# --------------------------------------------------------------------------- the run logger
def _has_moviepy() -> bool:
    try:
        import moviepy  # noqa: F401
    except ImportError:
        return False
    return True


class RunLogger:
    """The loop's logger hook: ``log_row`` after each metrics row, ``maybe_video`` after each
    iteration, ``close`` at the end.

    Args:
        cfg: the run's :class:`~curiosity_rl.training.config.Config`.
        run_dir: the run directory (already created).
        frames: frames already collected (a resumed run: the next video is the first
            multiple of ``video_every_frames`` after them).
    """

    def __init__(self, cfg, run_dir: str | os.PathLike, frames: int = 0):
        self.cfg, self.run_dir = cfg, Path(run_dir)
        lcfg = cfg.logger
        self.backend = lcfg.backend
        self.every = lcfg.video_every_frames
        self.next_video = None if self.every is None else (frames // self.every + 1) * self.every
        self.logger = None
        exp_name = self.run_dir.name
        if self.backend == "tensorboard":
            from torchrl.record.loggers import TensorboardLogger

            self.logger = TensorboardLogger(exp_name=exp_name, log_dir=str(self.run_dir / "tensorboard"))
        elif self.backend == "wandb":
            from torchrl.record.loggers import WandbLogger

            os.environ.setdefault("WANDB_SILENT", "true")
            self.logger = WandbLogger(exp_name=exp_name, offline=True, save_dir=str(self.run_dir / "wandb"),
                                      project=lcfg.wandb_project, config=_config_dict(cfg))

    def log_row(self, row: dict) -> None:
        """Log every finite numeric column of a metrics row as ``train/<column>`` at ``frames``."""
        if self.logger is None:
            return
        step = int(row["frames"])
        for key, value in row.items():
            if key in ("frames", "iteration") or isinstance(value, bool) or not isinstance(value, (int, float)):
                continue
            if math.isfinite(value):
                self.logger.log_scalar(f"train/{key}", float(value), step=step)

    def video_due(self, frames: int, last: bool = False) -> bool:
        return self.next_video is not None and (frames >= self.next_video or last)

    def maybe_video(self, frames: int, policy, obs_norm=None, last: bool = False) -> Path | None:
        """Record a video if ``frames`` reached the next multiple of ``video_every_frames``
        (or ``last`` is set: the run's final iteration). ``obs_norm`` is the training env's
        observation normaliser, copied frozen into the video env."""
        if not self.video_due(frames, last):
            return None
        from curiosity_rl.envs import make_eval_env

        while self.next_video <= frames:
            self.next_video += self.every
        env = make_eval_env(self.cfg.env, seed=self.cfg.seed + _VIDEO_SEED_OFFSET + frames,
                            obs_norm_state_dict=None if obs_norm is None else obs_norm.state_dict())
        try:
            episode = record_episode(policy, env)
        finally:
            env.close()
        path = write_mp4(self.run_dir / "videos" / f"frames_{frames:09d}.mp4", episode.frames, episode.fps)
        if self.logger is not None:
            self.logger.log_scalar("video/episode_return", episode.episode_return, step=frames)
            if _has_moviepy():  # TensorBoard's and W&B's video encoders need moviepy
                video = torch.from_numpy(episode.frames).permute(0, 3, 1, 2).unsqueeze(0)  # (1, T, C, H, W)
                self.logger.log_video("video/episode", video, step=frames, fps=int(round(episode.fps)))
        return path

    def close(self) -> None:
        if self.logger is None:
            return
        experiment = getattr(self.logger, "experiment", None)
        if self.backend == "tensorboard" and experiment is not None:
            experiment.flush()
            experiment.close()
        elif self.backend == "wandb" and experiment is not None:
            experiment.finish()
        self.logger = None


def _config_dict(cfg) -> dict:
    from curiosity_rl.training.config import config_to_dict

    return config_to_dict(cfg)
