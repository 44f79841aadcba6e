"""Behaviour of ``env.py`` beyond parity: action map, limits, preview, reward terms, episode end."""

from __future__ import annotations

import math
import pathlib
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import env as cb  # noqa: E402


def test_action_map_is_piecewise_linear_with_coast_at_zero():
    assert cb.action_to_power(1.0) == 75_000.0
    assert cb.action_to_power(-1.0) == -50_000.0
    assert cb.action_to_power(0.0) == 0.0
    assert cb.action_to_power(0.5) == 37_500.0
    assert cb.action_to_power(-0.5) == -25_000.0
    assert cb.action_to_power(3.0) == 75_000.0 and cb.action_to_power(-7.0) == -50_000.0


def test_power_is_clipped_by_the_acceleration_limit_only_where_it_binds():
    # At 5 m/s, 3 m/s² needs (3 + c_r g + k v²) m v ≈ 22.7 kW < 75 kW: the acceleration limit binds.
    u = cb.clip_power(75_000.0, 5.0)
    assert u == pytest.approx((3.0 + 0.015 * 9.81 + 1.2 * 0.29 * 2.38 / (2 * 1443) * 25.0) * 1443 * 5.0, rel=1e-12)
    # At 25 m/s it would need ≈ 123 kW: the power limit binds.
    assert cb.clip_power(75_000.0, 25.0) == 75_000.0
    assert cb.clip_power(-50_000.0, 25.0) == -50_000.0
    # At rest no regeneration.
    assert cb.clip_power(-50_000.0, 0.0) == 0.0


def test_sensor_previews_150_m_like_longicontrol():
    assert cb.sensor(0.0) == pytest.approx((50 / 3.6, 50 / 3.6, 50 / 3.6, 150.0, 150.0))
    assert cb.sensor(200.0) == pytest.approx((50 / 3.6, 80 / 3.6, 80 / 3.6, 50.0, 150.0))
    assert cb.sensor(450.0) == pytest.approx((80 / 3.6, 40 / 3.6, 40 / 3.6, 50.0, 150.0))
    assert cb.sensor(620.0) == pytest.approx((40 / 3.6, 50 / 3.6, 50 / 3.6, 130.0, 150.0))
    assert cb.sensor(900.0) == pytest.approx((50 / 3.6, 50 / 3.6, 50 / 3.6, 150.0, 150.0))
    assert cb.speed_limit(249.9) == pytest.approx(50 / 3.6) and cb.speed_limit(250.0) == pytest.approx(80 / 3.6)


def test_reward_is_longicontrols_weighted_sum():
    e = cb.CaseBEnv(zeta_energy=0.25)
    e.reset()
    prev_a = 0.0
    for k in range(80):
        _, r, _, _, info = e.step(np.array([1.0 if k < 60 else -0.2], dtype=np.float32))
        lim = cb.speed_limit(info["x"])
        forward = abs(info["v"] - lim) / lim
        energy = (1.1 if info["u"] >= 0 else 0.9) * info["u"] / 75_000.0
        jerk = abs(info["accel"] - prev_a) / 0.1 / 60.0
        shock = 1.0 if info["v"] > lim else 0.0
        assert r == pytest.approx(-(forward + 0.25 * energy + jerk + shock), rel=1e-12, abs=1e-12)
        prev_a = info["accel"]
    assert info["terms"]["shock"] == 1.0  # 60 steps at full power exceed 50 km/h


def test_observation_is_min_max_scaled():
    e = cb.CaseBEnv()
    obs, _ = e.reset()
    assert obs.shape == (7,) and obs.dtype == np.float32
    np.testing.assert_allclose(obs, [0.0, 0.5, (50 / 3.6) / 37, (50 / 3.6) / 37, (50 / 3.6) / 37, 1.0, 1.0], rtol=1e-6)


def test_episode_is_truncated_after_1800_steps_when_the_car_stays():
    e = cb.CaseBEnv()
    e.reset()
    for k in range(1800):
        _, _, terminated, truncated, info = e.step(np.array([0.0], dtype=np.float32))
        assert not terminated
        assert truncated == (k == 1799)
    assert info["x"] == 0.0 and info["energyJ"] == 0.0


def test_bad_input_is_rejected_with_a_reason():
    with pytest.raises(ValueError, match="unknown reward weight"):
        cb.CaseBEnv(weights={"speed": 1.0})
    with pytest.raises(ValueError, match="energy must be finite"):
        cb.CaseBEnv(zeta_energy=math.nan)
    e = cb.CaseBEnv()
    e.reset()
    with pytest.raises(ValueError, match="action must be finite"):
        e.step(np.array([np.nan]))
    with pytest.raises(ValueError, match="commanded power must be finite"):
        e.step_power(math.inf)
