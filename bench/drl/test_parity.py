"""Parity of ``env.py`` with ecodrive's own simulator (``examples/replay_actions.rs``).

One fixed sequence of normalised actions (accelerate, cruise, brake to a standstill, keep braking
at rest, accelerate again, coast, brake) is stepped through ``CaseBEnv.step``; the powers it
commands (``action_to_power``) are replayed by ``cargo run --release --example replay_actions``.
Both must give the same x and v at every step, the same applied (clipped) power and the same
battery energy to 1e-6 relative. A second sequence runs at full power to the end of the track
and checks that both stop after the same step at x ≥ 1000 m.

Run from the repository root: ``python -m pytest bench/drl/test_parity.py``.
"""

from __future__ import annotations

import json
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))

import env as case_b  # noqa: E402

RTOL = 1e-6


def replay_in_rust(powers: list[float]) -> dict:
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "--example", "replay_actions"],
        input=json.dumps(powers),
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def run_in_env(actions: list[float]) -> tuple[dict, list[float]]:
    e = case_b.CaseBEnv()
    e.reset(seed=0)
    xs, vs, us, commanded = [0.0], [0.0], [], []
    energy = 0.0
    for a in actions:
        commanded.append(case_b.action_to_power(a))
        _, reward, terminated, truncated, info = e.step(np.array([a], dtype=np.float32))
        assert math.isfinite(reward)
        xs.append(info["x"])
        vs.append(info["v"])
        us.append(info["u"])
        energy = info["energyJ"]
        if terminated or truncated:
            break
    return {"x": xs, "v": vs, "u": us, "energyJ": energy}, commanded


def close(a: float, b: float) -> bool:
    return abs(a - b) <= RTOL * max(abs(a), abs(b)) + 1e-12


def assert_same(py: dict, rs: dict) -> None:
    assert len(py["x"]) == len(rs["x"]), (len(py["x"]), len(rs["x"]))
    for k in range(len(rs["x"])):
        assert close(py["x"][k], rs["x"][k]), f"x differs at step {k}: {py['x'][k]} vs {rs['x'][k]}"
        assert close(py["v"][k], rs["v"][k]), f"v differs at step {k}: {py['v'][k]} vs {rs['v'][k]}"
    for k in range(len(rs["u"])):
        assert close(py["u"][k], rs["u"][k]), f"u differs at step {k}: {py['u'][k]} vs {rs['u'][k]}"
    assert close(py["energyJ"], rs["energyJ"]), (py["energyJ"], rs["energyJ"])


def mixed_sequence() -> list[float]:
    f32 = lambda a: float(np.float32(a))  # the env sees float32 actions, as SB3 gives them
    seq = []
    seq += [f32(1.0)] * 120  # full power: acceleration-limited, then power-limited
    seq += [f32(0.12)] * 80  # part power
    seq += [f32(0.0)] * 40  # coast
    seq += [f32(-1.0)] * 110  # full regen: acceleration-limited braking down to a standstill
    seq += [f32(-0.3)] * 10  # braking at rest: the standstill rule holds v = 0
    seq += [f32(0.05 + 0.9 * abs(math.sin(0.07 * k))) for k in range(90)]  # varying power
    seq += [f32(-0.4)] * 50  # moderate braking
    return seq


def test_env_matches_ecodrive_simulator_step_by_step():
    actions = mixed_sequence()
    py, commanded = run_in_env(actions)
    rs = replay_in_rust(commanded)
    assert len(rs["x"]) == len(actions) + 1  # the sequence ends before the 1000 m line
    assert_same(py, rs)
    # The sequence really exercises the limits it is meant to test.
    v = np.array(rs["v"])
    assert v.max() > 15.0
    assert np.any(v[1:] == 0.0)  # reached a standstill and stayed there
    u = np.array(rs["u"])
    assert np.any(np.array(commanded) - u > 1.0)  # the acceleration limit clipped drive power
    assert np.any(u - np.array(commanded) > 1.0)  # ... and regen power
    assert rs["energyJ"] > 0.0
    # No regeneration is credited at standstill (braking at rest applies 0 W).
    at_rest = [k for k in range(len(u)) if v[k] == 0.0]
    assert len(at_rest) >= 10 and all(u[k] >= 0.0 for k in at_rest)
    # |v̇| <= 3 m/s² holds over every step (mean acceleration of each step), within rounding.
    assert np.abs(np.diff(v) / 0.1).max() <= 3.0 + 1e-9
    # 1e-6 is the contract; the implementations are the same operations in the same order and
    # agree far closer. 1e-12 also catches a substep mismatch (9 vs 10 RK4 substeps differ by
    # ~6e-10 relative in x over 100 steps), which 1e-6 alone would not.
    rel = max(abs(p - r) / max(abs(r), 1e-9) for p, r in zip(py["x"] + py["v"], rs["x"] + rs["v"]))
    assert rel <= 1e-12, rel


def test_env_and_simulator_stop_after_the_same_step_at_the_finish():
    actions = [float(np.float32(0.6))] * 1000
    py, commanded = run_in_env(actions)
    rs = replay_in_rust(commanded)
    assert_same(py, rs)
    assert rs["x"][-1] >= 1000.0 > rs["x"][-2]
    assert len(rs["x"]) < len(actions) + 1


def test_standing_on_the_brake_earns_no_energy():
    py, commanded = run_in_env([-1.0] * 50)
    rs = replay_in_rust(commanded)
    assert_same(py, rs)
    assert rs["energyJ"] == 0.0 and max(rs["x"]) == 0.0


def test_energy_is_the_sum_of_eta_u_h():
    py, _ = run_in_env(mixed_sequence())
    manual = sum((1.1 if u >= 0 else 0.9) * u * 0.1 for u in py["u"])
    assert manual == pytest.approx(py["energyJ"], rel=1e-12)
