#!/usr/bin/env python
"""Does a Fisher-vector product on a subsample of the batch keep the TRPO step the same?

    python benchmarks/fvp_subsample.py            # Hopper-v5, default config, 20 batches

Collects batches with the default config's policy while training it with TRPO, and on each
batch computes the natural-gradient step of `TRPOLoss.trust_region_step` with
`fvp_subsample` in {1, 0.5, 0.2, 0.1} from the same starting parameters. It reports the
cosine between each subsampled step and the full-batch one, their KL, and the time of the
step. Results: benchmarks/results/fvp_subsample_<date>.json.
"""
from __future__ import annotations

import datetime as dt
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torch  # noqa: E402
from torchrl.collectors import Collector  # noqa: E402

from curiosity_rl.envs import make_env  # noqa: E402
from curiosity_rl.objectives import TRPOLoss  # noqa: E402
from curiosity_rl.objectives.trust_region import get_flat_params, set_flat_params  # noqa: E402
from curiosity_rl.training.agent import build_agent  # noqa: E402
from curiosity_rl.training.config import load_config  # noqa: E402

FRACTIONS = (1.0, 0.5, 0.2, 0.1)


def main(batches: int = 20) -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    cfg = load_config(str(ROOT / "configs" / "base.yaml"), [])  # the generic defaults (Hopper-v5)
    env = make_env(cfg.env, seed=0)
    agent = build_agent(cfg, env)
    loss = agent.loss
    params = list(loss.actor_network.parameters())
    collector = Collector(env, agent.collect_policy, frames_per_batch=cfg.collector.frames_per_batch,
                          total_frames=batches * cfg.collector.frames_per_batch, auto_register_policy_transforms=False)
    rows = []
    for i, batch in enumerate(collector):
        with torch.no_grad():
            loss.value_estimator(batch)
        theta0 = get_flat_params(params)
        steps, times, kls = {}, {}, {}
        for fraction in FRACTIONS:
            set_flat_params(params, theta0)
            probe = TRPOLoss(loss.actor_network, loss.critic_network, max_kl=cfg.trpo.max_kl,
                             cg_iters=cfg.trpo.cg_iters, cg_damping=cfg.trpo.cg_damping, fvp_subsample=fraction)
            t = time.perf_counter()
            info = probe.trust_region_step(batch)
            times[fraction] = time.perf_counter() - t
            steps[fraction] = get_flat_params(params) - theta0
            kls[fraction] = float(info["kl"])
        set_flat_params(params, theta0 + steps[1.0])  # train on with the full-batch step
        for critic_epoch in range(cfg.value.epochs):
            for mb in batch.reshape(-1).split(cfg.value.minibatch_size):
                agent.optimizers["critic"].zero_grad()
                loss.loss_critic(mb).backward()
                agent.optimizers["critic"].step()
        full = steps[1.0]
        row = {"batch": i, "kl": kls, "time_s": times,
               "cosine_to_full": {f: float(steps[f] @ full / (steps[f].norm() * full.norm()).clamp_min(1e-12))
                                  for f in FRACTIONS}}
        rows.append(row)
        print(i, {f: round(row["cosine_to_full"][f], 4) for f in FRACTIONS}, {f: round(times[f] * 1e3) for f in FRACTIONS})
    collector.shutdown()
    summary = {str(f): {"median_cosine_to_full": statistics.median(r["cosine_to_full"][f] for r in rows),
                        "min_cosine_to_full": min(r["cosine_to_full"][f] for r in rows),
                        "median_step_ms": 1e3 * statistics.median(r["time_s"][f] for r in rows),
                        "median_kl": statistics.median(r["kl"][f] for r in rows)} for f in FRACTIONS}
    out = ROOT / "benchmarks" / "results" / f"fvp_subsample_{dt.date.today().isoformat()}.json"
    out.write_text(json.dumps({"command": "python benchmarks/fvp_subsample.py", "summary": summary,
                               "rows": [{**r, "kl": {str(k): v for k, v in r["kl"].items()},
                                         "time_s": {str(k): v for k, v in r["time_s"].items()},
                                         "cosine_to_full": {str(k): v for k, v in r["cosine_to_full"].items()}}
                                        for r in rows]}, indent=1) + "\n")
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
