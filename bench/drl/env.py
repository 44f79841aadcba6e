"""Case B of the paper (section 7.2) as a Gymnasium environment for the DRL baselines.

The plant, integrator, control step, limits, track and energy are EXACTLY those of ecodrive's
simulator (``src/sim/plant.rs``, ``src/cases.rs``, ``src/model/``): the same floating-point
operations in the same order, so that ``test_parity.py`` can compare this environment with
``cargo run --release --example replay_actions`` to 1e-6 relative (in practice the two agree
bit for bit).

Plant (BMW i3, ``TruthPlant::Car(CarParams::default())``)::

    ẋ = max(v, 0)
    m v̇ = u / max(v, 1 m/s) − ½ ρ c_d A_f v² − m g (sin α + c_r cos α),   α = 0 (flat track)

with m = 1443 kg, ρ = 1.2 kg/m³, c_d = 0.29, A_f = 2.38 m², g = 9.81 m/s², c_r = 0.015 and u the
power [W]. At standstill (v ≤ 0) a negative v̇ is held at 0 (no rolling back); v is clipped at 0
after every RK4 substep. One control step h = 0.1 s holds u constant and integrates SUBSTEPS = 10
classic RK4 substeps of h/10.

Action map (documented choice): the action a ∈ [−1, 1] is a normalised power, piecewise linear
so that a = 0 means coasting (zero power), as LongiControl's action 0 means its "coast"
acceleration::

    u_cmd = a · 75 kW   for a ≥ 0
    u_cmd = a · 50 kW   for a < 0

Limits, applied to u_cmd in this order each step:

1. power: u ← clamp(u_cmd, −50 kW, 75 kW) (``CASE_B_POWER``);
2. acceleration |v̇| ≤ a_max = 3 m/s² (``CASE_B_ACCEL_MAX``): the power is clipped with the
   plant's exact inverse model π(v, v̇) = (v̇ − θ_1 − θ_v² v²) · max(v, 1)/θ_p
   (``Model::inverse`` of ``CarParams::true_model``; θ_p = 1/m, θ_1 = −c_r g,
   θ_v² = −ρ c_d A_f/(2m))::

       u ← clamp(u, π(v_b, −a_max), π(v_k, +a_max)),
       v_b = clamp(1 m/s, v_low, v_k),  v_low = max(v_k − a_max h, 0)

   v_low is the lowest speed the step can reach. With u ≥ 0 held, v̇ falls as v rises
   (u/max(v, 1) and drag both), so the drive bound at the start speed v_k holds over the whole
   step. With u < 0 held, the deceleration |u|/(m max(v, 1)) + c_r g + ρ c_d A_f v²/(2m) grows as
   v falls above 1 m/s (for v below 70 m/s) and as v rises below 1 m/s (drag only), so over
   [v_low, v_k] it peaks at v_b; bounding it there keeps |v̇| ≤ a_max over the whole step.
   At standstill (v_k = 0) the lower bound is 0 W: a car at rest has no kinetic energy to
   recover, and without this rule the power model (force u/max(v, 1 m/s), battery energy η u h)
   would credit up to 0.9 · 4.1 kW of regeneration for standing still on the brake — an agent
   would learn to wait at the start line braking.
   (Clipping both at v_k instead lets the mean deceleration of a step reach 3.4 m/s² when
   braking near 1 m/s.)

Energy (paper eqs. efficiency/energy, θ7 = 1.1, θ8 = 0.9): E += η(u) u h with η = 1.1 for u ≥ 0
and 0.9 for u < 0, evaluated on the applied u; kWh = J / 3.6e6.

Track (``cases::case_b_route``, LongiControl's deterministic track): 1000 m, speed limits
50 / 80 / 40 / 50 km/h from 0 / 250 / 500 / 750 m, start at rest at x = 0. An episode terminates
after the first step that ends at x ≥ 1000 m and is truncated after 1800 steps (180 s, LongiControl's
``max_episode_steps``).

Reward — LongiControl (Dohmen et al. 2021, "LongiControl: A Reinforcement Learning Environment for
Longitudinal Vehicle Control"), as implemented in ``gym_longicontrol/envs/deterministic_track.py``
(``get_reward``) of the authors' repository dynamik1703/gym_longicontrol, with weights
(forward, energy, jerk, shock) = (1.0, 0.5, 1.0, 1.0) registered in its ``__init__.py``::

    r = −( w_f · |v − v_lim| / v_lim
         + ζ_energy · P_batt / P_max
         + w_j · |a_k − a_{k−1}| / h / ((a_max − a_min) / h)
         + w_s · [v > v_lim] )

with v, v_lim the speed and the current speed limit after the step, P_max = 75 kW, a_max − a_min
= 6 m/s². LongiControl's energy term is its predicted electric power per step over the maximal one,
``(P·h/3600)/(P_max·h/3600)``; here P_batt = η(u)·u is the exact battery power of the paper's
efficiency model (assumption: it replaces LongiControl's learnt power regressor, so the reward
measures the energy this benchmark reports). LongiControl's acceleration is the one it commands
for the whole step; here a_k = (v_{k+1} − v_k)/h, the mean acceleration over the step (assumption:
the plant is power-driven, so the acceleration is a result, not the command).

Observation (LongiControl's ``get_state`` without its constant ``energy_factor`` feature, which
is fixed per run here), min–max scaled as its ``feature_scaling`` ((X − X_min)/(X_max − X_min))::

    [v, a_{k−1}, v_lim, v_lim,next, v_lim,next2, d_next, d_next2]

with X_min = (0, −3, 0, 0, 0, 0, 0), X_max = (37, 3, 37, 37, 37, 150, 150) (m/s, m/s², m);
a_{k−1} is the last step's mean acceleration. The preview ("sensor") reaches 150 m: a sign
farther than that, or none, reads as the current limit at distance 150 m (LongiControl's
``sensor``). Scaled values can leave [0, 1] (e.g. v > 37 m/s), so the observation space is
unbounded.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

# --- ecodrive constants (src/sim/plant.rs CarParams::default, src/cases.rs) -------------------
MASS = 1443.0
AIR_DENSITY = 1.2
DRAG_COEFFICIENT = 0.29
FRONTAL_AREA = 2.38
GRAVITY = 9.81
ROLLING_RESISTANCE = 0.015
POWER_INPUT_MIN_SPEED = 1.0  # src/model/vehicle.rs
P_MIN, P_MAX = -50_000.0, 75_000.0  # CASE_B_POWER [W]
ACCEL_MAX = 3.0  # CASE_B_ACCEL_MAX [m/s²]
ETA_DRIVE, ETA_REGEN = 1.1, 0.9  # Efficiency::default (θ7, θ8)
KMH = 1.0 / 3.6  # cases::KMH
STEP = 0.1  # control step h [s]
SUBSTEPS = 10  # RK4 substeps per control step (examples/replay_actions.rs uses the same)
TRACK_LENGTH = 1000.0
SIGNS = ((0.0, 50.0), (250.0, 80.0), (500.0, 40.0), (750.0, 50.0))  # CASE_B_SIGNS (m, km/h)
MAX_EPISODE_STEPS = 1800

# Model::new(vec![UOverV, One, V2], ...) of CarParams::true_model, same expressions as Rust.
THETA_P = 1.0 / MASS
THETA_1 = -ROLLING_RESISTANCE * GRAVITY
THETA_V2 = -AIR_DENSITY * DRAG_COEFFICIENT * FRONTAL_AREA / (2.0 * MASS)

# --- LongiControl constants ----------------------------------------------------------------
SENSOR_RANGE = 150.0  # m
SPEED_OBS_MAX = 37.0  # LongiControl BMW i3 velocity_limits[1] [m/s]
DEFAULT_WEIGHTS = {"forward": 1.0, "energy": 0.5, "jerk": 1.0, "shock": 1.0}
OBS_MIN = np.array([0.0, -ACCEL_MAX, 0.0, 0.0, 0.0, 0.0, 0.0])
OBS_MAX = np.array(
    [SPEED_OBS_MAX, ACCEL_MAX, SPEED_OBS_MAX, SPEED_OBS_MAX, SPEED_OBS_MAX, SENSOR_RANGE, SENSOR_RANGE]
)


def action_to_power(a: float) -> float:
    """Normalised action a ∈ [−1, 1] (clipped) → commanded power [W]: 75 kW·a if a ≥ 0, else 50 kW·a."""
    a = min(max(float(a), -1.0), 1.0)
    return a * P_MAX if a >= 0.0 else -a * P_MIN


def speed_limit(x: float) -> float:
    """Speed limit [m/s] at position x [m]: the last sign at or before x (``cases::route_from_signs``)."""
    lim = SIGNS[0][1]
    for pos, kmh in SIGNS:
        if pos <= x + 1e-9:
            lim = kmh
    return lim * KMH


def sensor(x: float) -> tuple[float, float, float, float, float]:
    """(v_lim, v_next, v_next2, d_next, d_next2) as LongiControl's ``sensor`` with a 150 m range."""
    i = 0
    for j, (pos, _) in enumerate(SIGNS):
        if pos <= x + 1e-9:
            i = j
    cur = SIGNS[i][1] * KMH
    out_lim, out_d = [], []
    prev = cur
    for k in (i + 1, i + 2):
        if k < len(SIGNS) and SIGNS[k][0] - x <= SENSOR_RANGE:
            prev = SIGNS[k][1] * KMH
            out_lim.append(prev)
            out_d.append(SIGNS[k][0] - x)
        else:
            out_lim.append(prev)
            out_d.append(SENSOR_RANGE)
    return cur, out_lim[0], out_lim[1], out_d[0], out_d[1]


def inverse(v: float, vdot: float) -> float:
    """Exact inverse model π(v, v̇) [W] (``Model::inverse`` of the car's true model, α = 0)."""
    resistance = 0.0
    resistance += THETA_1 * 1.0
    resistance += THETA_V2 * (v * v)
    gain = THETA_P / max(v, POWER_INPUT_MIN_SPEED)
    return (vdot - resistance) / gain


def battery_power(u: float) -> float:
    """η(u)·u [W] with η = 1.1 (u ≥ 0) or 0.9 (u < 0) (``Model::battery_power``, power input)."""
    return (ETA_DRIVE if u >= 0.0 else ETA_REGEN) * u


def _accel(x: float, v: float, u: float) -> float:
    # Motion::raw_accel (src/sim/plant.rs) for the Car, slope(x) = 0, then the standstill rule
    # of `derivative`: the same operations in the same order (constants folded by 1/m).
    alpha = 0.0
    gain = 1.0 / MASS
    drag = 0.5 * AIR_DENSITY * DRAG_COEFFICIENT * FRONTAL_AREA / MASS
    a = (
        u * gain / max(v, POWER_INPUT_MIN_SPEED)
        - drag * v * v
        - GRAVITY * (math.sin(alpha) + ROLLING_RESISTANCE * math.cos(alpha))
    )
    if v <= 0.0 and a < 0.0:
        a = 0.0
    return a


def rk4_step(x: float, v: float, u: float, dt: float) -> tuple[float, float]:
    """One classic RK4 step with u held (``TruthPlant::rk4_step``); v clipped at 0 afterwards."""
    k1x, k1v = max(v, 0.0), _accel(x, v, u)
    x2, v2 = x + 0.5 * dt * k1x, v + 0.5 * dt * k1v
    k2x, k2v = max(v2, 0.0), _accel(x2, v2, u)
    x3, v3 = x + 0.5 * dt * k2x, v + 0.5 * dt * k2v
    k3x, k3v = max(v3, 0.0), _accel(x3, v3, u)
    x4, v4 = x + dt * k3x, v + dt * k3v
    k4x, k4v = max(v4, 0.0), _accel(x4, v4, u)
    nx = x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
    nv = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    return nx, max(nv, 0.0)


def advance(x: float, v: float, u: float, h: float = STEP, substeps: int = SUBSTEPS) -> tuple[float, float]:
    """Integrates h [s] with u held in `substeps` RK4 steps (``TruthPlant::advance``)."""
    n = max(substeps, 1)
    dt = h / n
    for _ in range(n):
        x, v = rk4_step(x, v, u, dt)
    return x, v


def clip_power(u_cmd: float, v: float) -> float:
    """Power limits, then |v̇| ≤ 3 m/s² over the step via the exact inverse model (see above)."""
    v_low = max(v - ACCEL_MAX * STEP, 0.0)
    v_brake = min(max(v_low, POWER_INPUT_MIN_SPEED), v)
    lo = max(P_MIN, inverse(v_brake, -ACCEL_MAX))
    if v <= 0.0:
        lo = max(lo, 0.0)
    hi = min(P_MAX, inverse(v, ACCEL_MAX))
    return min(max(u_cmd, lo), hi)


class CaseBEnv(gym.Env):
    """The paper's case B (BMW i3 on LongiControl's 1000 m track) with LongiControl's reward.

    Parameters: ``zeta_energy`` — weight ζ_energy of the energy term (LongiControl: 0.5);
    ``weights`` — optional dict overriding forward/jerk/shock weights (default 1.0 each).
    ``info`` of every step carries x [m], v [m/s], t [s], the applied power u [W], the step's
    battery energy [J], the cumulative energy [J] and kWh, the current limit [m/s] and the reward
    terms.
    """

    metadata = {"render_modes": []}

    def __init__(self, zeta_energy: float = 0.5, weights: dict | None = None):
        super().__init__()
        w = dict(DEFAULT_WEIGHTS)
        if weights:
            unknown = set(weights) - set(w)
            if unknown:
                raise ValueError(f"unknown reward weight(s) {sorted(unknown)}; known: {sorted(w)}")
            w.update(weights)
        w["energy"] = float(zeta_energy)
        for k, val in w.items():
            if not math.isfinite(val):
                raise ValueError(f"reward weight {k} must be finite, got {val}")
        self.weights = w
        self.action_space = spaces.Box(low=-1.0, high=1.0, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(low=-np.inf, high=np.inf, shape=(7,), dtype=np.float32)
        self._reset_state()

    def _reset_state(self) -> None:
        self.x = 0.0
        self.v = 0.0
        self.t = 0.0
        self.prev_accel = 0.0
        self.energy_j = 0.0
        self.steps = 0

    def _obs(self) -> np.ndarray:
        lim, n1, n2, d1, d2 = sensor(self.x)
        raw = np.array([self.v, self.prev_accel, lim, n1, n2, d1, d2])
        return ((raw - OBS_MIN) / (OBS_MAX - OBS_MIN)).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._reset_state()
        return self._obs(), {}

    def step_power(self, u_cmd: float):
        """One control step with commanded power u_cmd [W] (clipped as documented)."""
        if not math.isfinite(u_cmd):
            raise ValueError(f"commanded power must be finite, got {u_cmd}")
        v0 = self.v
        u = clip_power(u_cmd, v0)
        e_step = battery_power(u) * STEP
        self.energy_j += e_step
        self.x, self.v = advance(self.x, self.v, u)
        self.t += STEP
        self.steps += 1
        accel = (self.v - v0) / STEP
        jerk = abs(accel - self.prev_accel) / STEP
        self.prev_accel = accel

        lim = speed_limit(self.x)
        r_forward = abs(self.v - lim) / lim
        r_energy = battery_power(u) / P_MAX
        r_jerk = jerk / ((ACCEL_MAX - (-ACCEL_MAX)) / STEP)
        r_shock = 1.0 if self.v > lim else 0.0
        w = self.weights
        reward = -(w["forward"] * r_forward + w["energy"] * r_energy + w["jerk"] * r_jerk + w["shock"] * r_shock)

        terminated = self.x >= TRACK_LENGTH
        truncated = (not terminated) and self.steps >= MAX_EPISODE_STEPS
        info = {
            "x": self.x,
            "v": self.v,
            "t": self.t,
            "u": u,
            "accel": accel,
            "energyStepJ": e_step,
            "energyJ": self.energy_j,
            "energyKwh": self.energy_j / 3.6e6,
            "speedLimit": lim,
            "terms": {"forward": r_forward, "energy": r_energy, "jerk": r_jerk, "shock": r_shock},
        }
        return self._obs(), float(reward), bool(terminated), bool(truncated), info

    def step(self, action):
        a = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        if not math.isfinite(a):
            raise ValueError(f"action must be finite, got {a}")
        return self.step_power(action_to_power(a))
