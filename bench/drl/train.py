"""Trains TD3 or SAC (stable-baselines3 defaults, CPU, one torch thread) on case B (``env.py``).

Paper section 7.2 compares its model-based plan with TD3 and SAC "kept at the package defaults"
on LongiControl's reward, and sweeps the energy weight ζ_energy (table sensitivity). This script
reproduces one cell: one algorithm, one seed, one ζ_energy.

Every ``--eval-every`` environment steps (default 5 000) and at the end, the deterministic policy
drives the track once from rest; the evaluation records

* ``energyKwh`` — battery energy Σ η(u_k) u_k h / 3.6e6 [kWh] (η = 1.1 drive, 0.9 regen),
* ``finalTime`` — time [s] at the end of the step that crosses x = 1000 m (``null`` if not reached),
* ``completed`` — whether 1000 m was reached within 1800 steps (180 s),
* ``maxSpeedExcessKmh`` — max over steps of max(0, v_k − v_lim(x_k)) [km/h],
* ``maxAbsAccel`` — max |v_{k+1} − v_k|/h [m/s²], ``episodeReturn`` — sum of rewards, ``steps``.

Output: ``<out-dir>/<algo>_zeta<z>_seed<s>.json`` (z printed with ``%g``), written atomically at
each evaluation so a run that is stopped keeps its curve so far (``finished`` is false until the
end). Fields: ``command`` (the exact command line), ``algo``, ``seed``, ``zetaEnergy``, ``steps``,
``evalEvery``, ``hyperparameters`` (what SB3 used), ``versions``, ``learningCurve`` (list of
evaluations with ``timesteps``), ``final`` (the last evaluation plus its trajectory ``x``, ``v``,
``u``), ``trainingEpisodes`` (count and returns of the training episodes), ``wallTimeS``,
``stepsPerSecond``, ``finished``.

Failure modes: an unknown algorithm, ``--steps`` or ``--eval-every`` < 1 or a non-finite
``--zeta-energy`` exit with an argparse error naming the argument.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import platform
import shlex
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import env as case_b  # noqa: E402


def evaluate(model, zeta_energy: float) -> dict:
    """One deterministic episode from rest; metrics as in the module doc, plus the trajectory."""
    e = case_b.CaseBEnv(zeta_energy=zeta_energy)
    obs, _ = e.reset()
    xs, vs, us = [0.0], [0.0], []
    ret, excess, max_acc = 0.0, 0.0, 0.0
    terminated = truncated = False
    info = {"energyKwh": 0.0, "t": 0.0}
    while not (terminated or truncated):
        action, _ = model.predict(obs, deterministic=True)
        obs, r, terminated, truncated, info = e.step(action)
        ret += r
        excess = max(excess, (info["v"] - info["speedLimit"]) * 3.6)
        max_acc = max(max_acc, abs(info["accel"]))
        xs.append(info["x"])
        vs.append(info["v"])
        us.append(info["u"])
    return {
        "energyKwh": info["energyKwh"],
        "finalTime": info["t"] if terminated else None,
        "completed": bool(terminated),
        "maxSpeedExcessKmh": max(excess, 0.0),
        "maxAbsAccel": max_acc,
        "episodeReturn": ret,
        "steps": e.steps,
        "trajectory": {"x": xs, "v": vs, "u": us},
    }


def positive_int(s: str) -> int:
    n = int(s)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be ≥ 1, got {n}")
    return n


def finite_float(s: str) -> float:
    z = float(s)
    if not math.isfinite(z):
        raise argparse.ArgumentTypeError(f"must be finite, got {s}")
    return z


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--algo", choices=["td3", "sac"], required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=positive_int, default=50_000, help="environment steps (benchmark: 50000)")
    p.add_argument("--zeta-energy", type=finite_float, default=0.5, help="LongiControl energy weight (0.5)")
    p.add_argument("--eval-every", type=positive_int, default=5_000)
    p.add_argument("--out-dir", default=str(HERE / "results"))
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    import torch
    import stable_baselines3 as sb3
    import gymnasium
    from stable_baselines3 import SAC, TD3
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(1)
    out_dir = pathlib.Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / f"{args.algo}_zeta{args.zeta_energy:g}_seed{args.seed}.json"
    command = shlex.join([os.path.basename(sys.executable), *sys.argv]) if argv is None else shlex.join(argv)

    env = case_b.CaseBEnv(zeta_energy=args.zeta_energy)
    algo = {"td3": TD3, "sac": SAC}[args.algo]
    model = algo("MlpPolicy", env, seed=args.seed, device="cpu", verbose=0)
    hyper = {
        k: (v if isinstance(v, (int, float, str, bool, type(None))) else repr(v))
        for k, v in {
            "learning_rate": model.learning_rate,
            "buffer_size": model.buffer_size,
            "learning_starts": model.learning_starts,
            "batch_size": model.batch_size,
            "tau": model.tau,
            "gamma": model.gamma,
            "train_freq": model.train_freq,
            "gradient_steps": model.gradient_steps,
            "action_noise": model.action_noise,
            "policy_kwargs": model.policy_kwargs,
            "net_arch": getattr(model.policy, "net_arch", None),
            "ent_coef": getattr(model, "ent_coef", None),
            "policy_delay": getattr(model, "policy_delay", None),
            "target_policy_noise": getattr(model, "target_policy_noise", None),
        }.items()
    }
    record = {
        "command": command,
        "algo": args.algo,
        "seed": args.seed,
        "zetaEnergy": args.zeta_energy,
        "steps": args.steps,
        "evalEvery": args.eval_every,
        "hyperparameters": hyper,
        "versions": {
            "python": platform.python_version(),
            "stable_baselines3": sb3.__version__,
            "torch": torch.__version__,
            "gymnasium": gymnasium.__version__,
            "numpy": np.__version__,
            "torchThreads": torch.get_num_threads(),
        },
        "learningCurve": [],
        "final": None,
        "trainingEpisodes": {"count": 0, "returns": []},
        "wallTimeS": 0.0,
        "stepsPerSecond": 0.0,
        "finished": False,
    }
    t0 = time.perf_counter()

    def write():
        wall = time.perf_counter() - t0
        record["wallTimeS"] = wall
        record["stepsPerSecond"] = model.num_timesteps / wall if wall > 0 else 0.0
        tmp = out.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(record, indent=1))
        tmp.replace(out)

    def curve_point(timesteps: int) -> dict:
        ev = evaluate(model, args.zeta_energy)
        ev.pop("trajectory")
        ev["timesteps"] = timesteps
        ev["wallTimeS"] = time.perf_counter() - t0
        return ev

    class Evaluate(BaseCallback):
        def _on_step(self) -> bool:
            for done, info in zip(self.locals.get("dones", []), self.locals.get("infos", [])):
                if done and "episode" in info:
                    record["trainingEpisodes"]["count"] += 1
                    record["trainingEpisodes"]["returns"].append(float(info["episode"]["r"]))
            if self.num_timesteps % args.eval_every == 0:
                pt = curve_point(self.num_timesteps)
                record["learningCurve"].append(pt)
                print(json.dumps({k: pt[k] for k in ("timesteps", "energyKwh", "finalTime", "completed",
                                                    "maxSpeedExcessKmh", "wallTimeS")}), flush=True)
                write()
            return True

    model.learn(total_timesteps=args.steps, callback=Evaluate())
    final = evaluate(model, args.zeta_energy)
    final["timesteps"] = model.num_timesteps
    record["final"] = final
    record["finished"] = True
    write()
    print(f"wrote {out} ({record['stepsPerSecond']:.1f} steps/s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
