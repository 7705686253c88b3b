#!/usr/bin/env python
"""Where one TRPO iteration's learning time goes, against the simulator's own cost per frame.

    python benchmarks/update_cost.py            # ~1 minute; writes benchmarks/results/update_cost_<date>.json
    python benchmarks/update_cost.py --config configs/trpo_hopper.yaml  # Hopper's own critic fit (20 x 128)

On real Hopper-v5 batches (default config: 1024 frames, 8 envs), each the median of
``--reps`` repetitions, in milliseconds per 1024-frame iteration:

* ``gae``           the value estimator (GAE) on the batch, no grad;
* ``trust_region``  ``TRPOLoss.trust_region_step`` (gradient, 10 CG iterations of
                    Fisher-vector products, line search);
* ``critic_fit``    ``fit_critic`` at the config's settings (base.yaml: 5 epochs of 64-sample
                    minibatches = 80 Adam steps), the path training uses;
* ``critic_plain``  the same Adam steps written as a bare PyTorch loop on tensors
                    (no TensorDict, no LossModule): the floor for these settings;
* ``raw_sim``       1024 raw gymnasium Hopper-v5 steps with random actions.

The point: at the learning settings (which a speed change must not alter), the critic's
80 Adam steps and the simulator alone set a floor on the end-to-end time per frame.
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import gymnasium  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from torchrl.collectors import Collector  # noqa: E402

from curiosity_rl.envs import make_env  # noqa: E402
from curiosity_rl.objectives.trust_region import get_flat_params, set_flat_params  # noqa: E402
from curiosity_rl.training.agent import build_agent  # noqa: E402
from curiosity_rl.training.updates.base import fit_critic  # noqa: E402
from curiosity_rl.training.config import load_config  # noqa: E402


def timed(fn, reps: int) -> float:
    out = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t) * 1000)
    return statistics.median(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reps", type=int, default=7)
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "base.yaml",
                        help="a Hopper-v5 config (default: the generic defaults, configs/base.yaml)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg = load_config(str(args.config), [])
    if cfg.env.name != "Hopper-v5":
        parser.error(f"--config's env.name is {cfg.env.name!r}; this benchmark measures Hopper-v5")
    env = make_env(cfg.env, seed=0)
    agent = build_agent(cfg, env)
    loss = agent.loss
    collector = Collector(env, agent.collect_policy, frames_per_batch=1024, total_frames=3 * 1024,
                          auto_register_policy_transforms=False)
    batch = [b.clone() for b in collector][-1]
    collector.shutdown()
    keys = loss.tensor_keys
    critic = loss.critic_network
    actor_params = list(loss.actor_network.parameters())
    critic_params = list(critic.parameters())
    theta0, phi0 = get_flat_params(actor_params).clone(), get_flat_params(critic_params).clone()
    opt = torch.optim.Adam(critic.parameters(), lr=cfg.value.lr)

    def gae():
        with torch.no_grad():
            loss.value_estimator(batch)

    gae()

    def trust_region():
        set_flat_params(actor_params, theta0)  # every repetition steps from the same policy
        loss.trust_region_step(batch)

    critic_keys = [*critic.in_keys, keys.value_target]

    def critic_fit():
        set_flat_params(critic_params, phi0)
        fit_critic(loss.loss_critic, opt, batch, critic_keys, cfg.value.epochs, cfg.value.minibatch_size)

    obs = batch["observation"].reshape(-1, batch["observation"].shape[-1])
    target = batch[keys.value_target].reshape(-1, 1)
    net = critic.module

    def critic_plain():
        set_flat_params(critic_params, phi0)
        n = obs.shape[0]
        for _ in range(cfg.value.epochs):
            perm = torch.randperm(n)
            for i in range(0, n, cfg.value.minibatch_size):
                idx = perm[i:i + cfg.value.minibatch_size]
                opt.zero_grad()
                ((net(obs[idx]) - target[idx]) ** 2).mean().backward()
                opt.step()

    sim = gymnasium.make("Hopper-v5")
    sim.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(1024, 3)).astype(np.float32)

    def raw_sim():
        for a in actions:
            _, _, term, trunc, _ = sim.step(a)
            if term or trunc:
                sim.reset()

    results = {}
    for name, fn in [("gae", gae), ("trust_region", trust_region), ("critic_fit", critic_fit),
                     ("critic_plain", critic_plain), ("raw_sim", raw_sim)]:
        fn()  # warm-up
        results[name] = round(timed(fn, args.reps), 2)
    for name, ms in results.items():
        print(f"{name:14s} {ms:8.1f} ms per 1024 frames  ({ms * 1000 / 1024:6.1f} us/frame)")
    critic = min(results["critic_fit"], results["critic_plain"])
    floor = results["raw_sim"] + critic + results["trust_region"] + results["gae"]
    print(f"floor (raw sim + the cheaper critic fit + trust region + GAE): {floor:.1f} ms -> at most "
          f"{1024 / floor * 1000:,.0f} frames/s end to end, with zero collection overhead")
    out = ROOT / "benchmarks" / "results" / f"update_cost_{dt.date.today().isoformat()}.json"
    if out.exists():  # never overwrite an earlier run of the same day
        out = out.with_name(f"update_cost_{dt.datetime.now().strftime('%Y-%m-%dT%H%M')}.json")
    out.write_text(json.dumps({
        "command": "python benchmarks/update_cost.py " + " ".join(sys.argv[1:]), "reps": args.reps,
        "config": os.path.relpath(args.config.resolve(), ROOT),
        "critic_fit_settings": {"epochs": cfg.value.epochs, "minibatch_size": cfg.value.minibatch_size},
        "ms_per_1024_frames": results,
        "floor_frames_per_s": round(1024 / floor * 1000, 1), "date": dt.datetime.now().isoformat(timespec="seconds"),
        "load_average": os.getloadavg(),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "torch": torch.__version__},
    }, indent=1) + "\n")
    print(f"wrote {out.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
