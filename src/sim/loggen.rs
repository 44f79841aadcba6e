//! Synthetic driving logs: a truth plant driven along a standard drive cycle.
//!
//! A driver (feedforward from the plant's *true* model plus a PI loop on speed) makes a
//! [`TruthPlant`] follow a drive cycle on a road with a slope profile along distance. The plant is
//! integrated with RK4 at `substeps` internal steps per sample under a zero-order-hold command, so
//! its neglected dynamics (the truck's motor lag T_m, the exact slope force
//! m g (sin α + c_r cos α)) are in the data exactly as they would be in a real log. What the log
//! records is what a data logger would see:
//!
//! ```text
//! v_k   = v(t_k) + e_v,          e_v ~ N(0, σ_v²)            [m/s], clipped at 0
//! u_k   = u_cmd(t_k) (1 + e_u),  e_u ~ N(0, σ_u²)            the *commanded* input, not u_m;
//!                                                             [`InputNoise`] says whether the
//!                                                             plant receives it (default)
//!                                                             (car: clipped to [−50, 75] kW)
//! α_k   = α(x(t_k))                                           [rad]
//! P_k   = η(P_mech) P_mech (1 + e_P),  e_P ~ N(0, σ_P²)       [W], η = 1.1 drive / 0.9 regen
//! ```
//! with P_mech = u_m v / R (truck: delivered torque) or u_m (car: power), the paper's
//! section 6.1 efficiency θ7 = 1.1, θ8 = 0.9.
//!
//! The drive cycles (t_s, v_mps at 1 Hz) are embedded from `data/cycles/*.csv` (see
//! `data/SOURCES.md`): `udds`, `hwfet`, `nedc`, `us06`, `wltc_class3b`, or `custom`.

use crate::data::Log;
use crate::error::finite_nonneg;
use crate::sim::{PlantDrive, PlantState, TruthPlant};
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// Case A's slope (paper section 7) α(x) = 0.02 sin(2πx/3000) + 0.01 sin(2πx/1100 + 0.5)
/// [rad]: the default slope of generated logs ([`SlopeProfile::CaseA`]).
pub fn case_a_slope(x: f64) -> f64 {
    use std::f64::consts::PI;
    0.02 * libm::sin(2.0 * PI * x / 3000.0) + 0.01 * libm::sin(2.0 * PI * x / 1100.0 + 0.5)
}

/// A speed trace to follow: times [s] (strictly increasing, first 0) and speeds [m/s].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct CustomCycle {
    /// Times [s], strictly increasing.
    pub t: Vec<f64>,
    /// Speeds [m/s], ≥ 0, one per time.
    pub v: Vec<f64>,
}

/// Road slope along distance, α(x) [rad], positive uphill.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", tag = "kind", deny_unknown_fields)]
pub enum SlopeProfile {
    /// Case A's α(x) = 0.02 sin(2πx/3000) + 0.01 sin(2πx/1100 + 0.5) ([`case_a_slope`]): varied
    /// enough that θ_α is identifiable. The default.
    #[default]
    CaseA,
    /// α = 0 everywhere (θ_α is then not identifiable; the log carries no `alpha`).
    Flat,
    /// α(x) = amplitude · sin(2π x / wavelength).
    Sine {
        /// Amplitude [rad].
        amplitude: f64,
        /// Wavelength [m], > 0.
        wavelength: f64,
    },
}

impl SlopeProfile {
    /// α at position x [m].
    pub fn at(&self, x: f64) -> f64 {
        match *self {
            SlopeProfile::CaseA => case_a_slope(x),
            SlopeProfile::Flat => 0.0,
            SlopeProfile::Sine {
                amplitude,
                wavelength,
            } => amplitude * libm::sin(2.0 * std::f64::consts::PI * x / wavelength),
        }
    }
}

/// Where the relative input noise e_u enters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum InputNoise {
    /// The command itself is noisy (driver/actuator jitter): the plant receives
    /// u_cmd (1 + e_u) and the log records exactly that. The output-error assumption of PEM
    /// (white noise on v only) then holds. The default.
    #[default]
    Command,
    /// Only the logged value is noisy (sensor noise): the plant receives u_cmd, the log
    /// u_cmd (1 + e_u), an errors-in-variables setting that PEM's covariance does not model.
    Measurement,
}

/// Options of [`generate_log`].
///
/// Defaults: `cycle` `"udds"`, `customCycle` none, `duration` 300 s, `sampleRate` 10 Hz,
/// `noiseSpeed` σ_v = 0.05 m/s, `noiseInput` σ_u = 0.01 (relative), `noisePower` σ_P = 0.01
/// (relative), `inputNoise` `command`, `seed` 1, `slope` case A, `speedScale` 1, `substeps` 10
/// RK4 steps per sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct LogGenOptions {
    /// Drive cycle: `udds`, `hwfet`, `nedc`, `us06`, `wltc_class3b`, or `custom` (then
    /// `customCycle` is the trace). A cycle shorter than `duration` is repeated.
    pub cycle: String,
    /// The trace for `cycle = "custom"`.
    pub custom_cycle: Option<CustomCycle>,
    /// Log length [s], > 0.
    pub duration: f64,
    /// Sampling rate [Hz], > 0 (the driver also updates its command at this rate).
    pub sample_rate: f64,
    /// σ_v [m/s] of the additive speed noise.
    pub noise_speed: f64,
    /// σ_u of the relative input noise (u_k = u_cmd (1 + e_u)).
    pub noise_input: f64,
    /// σ_P of the relative battery-power noise.
    pub noise_power: f64,
    /// Whether e_u is in the command or only in the record.
    pub input_noise: InputNoise,
    /// Seed of the noise generator (`ChaCha12Rng::seed_from_u64`).
    pub seed: u64,
    /// Slope profile along distance.
    pub slope: SlopeProfile,
    /// Factor on the cycle's speeds (> 0).
    pub speed_scale: f64,
    /// RK4 steps per sample interval (≥ 1).
    pub substeps: usize,
}

impl Default for LogGenOptions {
    fn default() -> Self {
        LogGenOptions {
            cycle: "udds".into(),
            custom_cycle: None,
            duration: 300.0,
            sample_rate: 10.0,
            noise_speed: 0.05,
            noise_input: 0.01,
            noise_power: 0.01,
            input_noise: InputNoise::Command,
            seed: 1,
            slope: SlopeProfile::CaseA,
            speed_scale: 1.0,
            substeps: 10,
        }
    }
}

// `CYCLE_NAMES` and `EMBEDDED`, generated by build.rs from its list of cycles.
include!(concat!(env!("OUT_DIR"), "/cycles.rs"));

/// The packed bytes of a named embedded cycle.
fn embedded_cycle(name: &str) -> Option<&'static [u8]> {
    EMBEDDED.iter().find(|(n, _)| *n == name).map(|&(_, b)| b)
}

/// Unpacks an embedded cycle: t_k = k s, v_k = (Σ_{j ≤ k} step_j) / 1000 m/s.
fn parse_cycle(bytes: &[u8]) -> CustomCycle {
    let mut c = CustomCycle::default();
    let mut mm = 0i64;
    for (k, pair) in bytes.chunks_exact(2).enumerate() {
        mm += i64::from(i16::from_le_bytes([pair[0], pair[1]]));
        c.t.push(k as f64);
        c.v.push(mm as f64 / 1000.0);
    }
    c
}

/// The speed trace of a named embedded cycle (`None` for an unknown name).
pub fn drive_cycle(name: &str) -> Option<CustomCycle> {
    embedded_cycle(name).map(parse_cycle)
}

fn validate_cycle(c: &CustomCycle) -> Result<()> {
    if c.t.len() != c.v.len() {
        return Err(Error::option(
            "customCycle",
            format!("{} times but {} speeds", c.t.len(), c.v.len()),
        ));
    }
    if c.t.len() < 2 {
        return Err(Error::TooFewRows {
            what: "customCycle".into(),
            rows: c.t.len(),
            needed: 2,
        });
    }
    for k in 0..c.t.len() {
        if !c.t[k].is_finite() {
            return Err(Error::NonFinite {
                row: k + 1,
                column: "t".into(),
            });
        }
        if !(c.v[k].is_finite() && c.v[k] >= 0.0) {
            return Err(Error::negative_speed(
                k + 1,
                c.v[k],
                "cycle speeds must be finite and non-negative",
            ));
        }
        if k > 0 && c.t[k] <= c.t[k - 1] {
            return Err(Error::time_not_increasing(k, &c.t));
        }
    }
    Ok(())
}

/// Cycle speed at time t (linear interpolation, the cycle repeated beyond its end).
fn cycle_speed(c: &CustomCycle, t: f64) -> f64 {
    let (t0, t1) = (c.t[0], c.t[c.t.len() - 1]);
    let period = t1 - t0;
    let tt = if t > t1 {
        t0 + (t - t0).rem_euclid(period)
    } else {
        t.max(t0)
    };
    let i = c.t.partition_point(|&x| x <= tt).clamp(1, c.t.len() - 1);
    let w = (tt - c.t[i - 1]) / (c.t[i] - c.t[i - 1]);
    c.v[i - 1] + w * (c.v[i] - c.v[i - 1])
}

/// Generates a log of `plant` following the drive cycle of `opts`.
///
/// Driver, updated at every sample t_k and held over the sample interval:
///
/// ```text
/// a_cmd = v̇_r + k_p (v_r − v) + k_i ∫(v_r − v) dt,   u_cmd = clip(π(v, a_cmd, α), u_min, u_max)
/// ```
/// where v_r is the cycle speed (scaled), v̇_r its forward difference over one sample, π the
/// inverse of the plant's true model, and k_p = min(0.5, 0.25/T_m) 1/s, k_i = k_p²/4 1/s²
/// (well damped through the motor lag T_m); the integrator stops while u is clipped
/// (anti-windup). The plant's input limits are [`TruthPlant::input_limits`].
///
/// Errors: an unknown cycle name or a bad `customCycle` ([`Error::InvalidOption`] and the log
/// errors naming the row), non-positive duration, sample rate or speed scale, negative noise,
/// more than 10⁷ samples; bad plant parameters ([`TruthPlant::validate`]) or a drive whose
/// simulation diverges (non-finite speed, input or power), naming `plant`.
pub fn generate_log(plant: &TruthPlant, opts: &LogGenOptions) -> Result<Log> {
    plant.validate()?;
    finite_nonneg("duration", opts.duration, false)?;
    finite_nonneg("sampleRate", opts.sample_rate, false)?;
    finite_nonneg("speedScale", opts.speed_scale, false)?;
    finite_nonneg("noiseSpeed", opts.noise_speed, true)?;
    finite_nonneg("noiseInput", opts.noise_input, true)?;
    finite_nonneg("noisePower", opts.noise_power, true)?;
    if let SlopeProfile::Sine {
        amplitude,
        wavelength,
    } = opts.slope
    {
        finite_nonneg("slope.wavelength", wavelength, false)?;
        if !(amplitude.is_finite() && amplitude.abs() < 0.5) {
            return Err(Error::option(
                "slope.amplitude",
                format!("must be finite with |amplitude| < 0.5 rad, got {amplitude}"),
            ));
        }
    }
    let cycle = if opts.cycle == "custom" {
        let c = opts.custom_cycle.clone().ok_or_else(|| {
            Error::option("customCycle", "cycle is `custom` but no customCycle given")
        })?;
        validate_cycle(&c)?;
        c
    } else {
        drive_cycle(&opts.cycle).ok_or_else(|| {
            Error::option(
                "cycle",
                format!(
                    "unknown cycle `{}`; expected one of {}, custom",
                    opts.cycle,
                    CYCLE_NAMES.join(", ")
                ),
            )
        })?
    };
    let n_f = (opts.duration * opts.sample_rate).floor() + 1.0;
    if n_f > 1e7 {
        return Err(Error::option(
            "duration",
            format!("duration × sampleRate gives {n_f} samples; at most 10⁷ are allowed"),
        ));
    }
    let n = n_f as usize;
    let h = 1.0 / opts.sample_rate;
    let model = plant.true_model();
    let [umin, umax] = plant.input_limits();
    let lag = plant.motor_lag();
    let kp = if lag > 0.0 {
        (0.25 / lag).min(0.5)
    } else {
        0.5
    };
    let ki = kp * kp / 4.0;
    let slope = |x: f64| opts.slope.at(x);
    let vr = |t: f64| opts.speed_scale * cycle_speed(&cycle, t);
    let mut rng = ChaCha12Rng::seed_from_u64(opts.seed);
    let std_normal = Normal::new(0.0, 1.0).map_err(|e| Error::option("seed", e.to_string()))?;

    let mut s = PlantState {
        x: 0.0,
        v: vr(0.0),
        um: 0.0,
    };
    let mut integ = 0.0;
    let mut log = Log {
        t: Vec::with_capacity(n),
        v: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
        alpha: (opts.slope != SlopeProfile::Flat).then(|| Vec::with_capacity(n)),
        power: Some(Vec::with_capacity(n)),
        input: plant.input_kind(),
        warnings: Vec::new(),
    };
    for k in 0..n {
        let t = k as f64 * h;
        let al = slope(s.x);
        let (r, r1) = (vr(t), vr(t + h));
        let e = r - s.v;
        let a_cmd = (r1 - r) / h + kp * e + ki * integ;
        let raw = model.inverse(s.v, a_cmd, al);
        let u = raw.clamp(umin, umax);
        if u == raw {
            integ += e * h;
        }
        let mut noise = || std_normal.sample(&mut rng);
        let mut un = u * (1.0 + opts.noise_input * noise());
        if opts.input_noise == InputNoise::Command
            || matches!(plant, TruthPlant::Physical(p) if p.drive == PlantDrive::Power)
        {
            // The applied command stays within the input limits; the car's logged power always
            // stays within the motor's [−50, 75] kW.
            un = un.clamp(umin, umax);
        }
        let applied = match opts.input_noise {
            InputNoise::Command => un,
            InputNoise::Measurement => u,
        };
        if k == 0 {
            s.um = applied;
        }
        let um = if lag > 0.0 { s.um } else { applied };
        let p = plant.battery_power(um, s.v, al, plant.accel(um, s.v, al));
        log.t.push(t);
        log.v.push((s.v + opts.noise_speed * noise()).max(0.0));
        log.u.push(un);
        if let Some(a) = log.alpha.as_mut() {
            a.push(al);
        }
        let pn = p * (1.0 + opts.noise_power * noise());
        if let Some(pw) = log.power.as_mut() {
            pw.push(pn);
        }
        s = plant.advance(&s, applied, h, opts.substeps, &slope);
        if !(s.v.is_finite() && s.x.is_finite() && un.is_finite() && pn.is_finite()) {
            return Err(Error::option(
                "plant",
                format!(
                    "the simulated drive diverged at t = {t:.1} s (speed {}, input {un}); \
                     check the plant parameters",
                    s.v
                ),
            ));
        }
    }
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_cycles_parse() {
        for name in CYCLE_NAMES {
            let c = drive_cycle(name).unwrap();
            assert!(c.t.len() > 500, "{name}");
            assert!(validate_cycle(&c).is_ok(), "{name}");
            let vmax = c.v.iter().cloned().fold(0.0, f64::max);
            assert!(vmax > 15.0 && vmax < 45.0, "{name} vmax {vmax}");
        }
    }

    #[test]
    fn packed_cycles_equal_the_csv_within_half_a_millimetre_per_second() {
        for name in CYCLE_NAMES {
            let text = std::fs::read_to_string(format!(
                "{}/data/cycles/{name}.csv",
                env!("CARGO_MANIFEST_DIR")
            ))
            .unwrap();
            let rows: Vec<(f64, f64)> = text
                .lines()
                .skip(1)
                .filter(|l| !l.trim().is_empty())
                .map(|l| {
                    let (a, b) = l.split_once(',').unwrap();
                    (a.trim().parse().unwrap(), b.trim().parse().unwrap())
                })
                .collect();
            let c = drive_cycle(name).unwrap();
            assert_eq!(c.t.len(), rows.len(), "{name}");
            for (k, &(t, v)) in rows.iter().enumerate() {
                assert_eq!(c.t[k], t, "{name} row {k}");
                assert!(
                    (c.v[k] - v).abs() <= 0.0005 + 1e-12,
                    "{name} row {k}: {} vs {v}",
                    c.v[k]
                );
            }
        }
    }

    #[test]
    fn truck_follows_the_cycle_and_records_the_command() {
        let plant = TruthPlant::truck();
        let opts = LogGenOptions {
            noise_speed: 0.0,
            noise_input: 0.0,
            noise_power: 0.0,
            ..Default::default()
        };
        let log = generate_log(&plant, &opts).unwrap();
        assert_eq!(log.len(), 3001);
        let c = drive_cycle("udds").unwrap();
        let mut sq = 0.0;
        for k in 0..log.len() {
            sq += (log.v[k] - cycle_speed(&c, log.t[k])).powi(2);
            assert!(log.u[k].abs() <= 4000.0 + 1e-9);
        }
        // A 40 t truck with a 1 m/s² traction limit cannot follow UDDS's steepest uphill ramps
        // exactly, but it tracks on average.
        let rms = (sq / log.len() as f64).sqrt();
        assert!(rms < 1.5, "rms tracking error {rms}");
        let a = log.alpha.as_ref().unwrap();
        assert!(a.iter().cloned().fold(0.0, f64::max) > 0.01);
    }

    #[test]
    fn car_power_stays_in_limits_and_bad_options_are_errors() {
        let log = generate_log(&TruthPlant::car(), &LogGenOptions::default()).unwrap();
        assert!(log.u.iter().all(|&u| (-50_000.0..=75_000.0).contains(&u)));
        let bad = LogGenOptions {
            cycle: "nope".into(),
            ..Default::default()
        };
        assert_eq!(
            generate_log(&TruthPlant::car(), &bad).unwrap_err().code(),
            "INVALID_OPTION"
        );
        let bad = LogGenOptions {
            sample_rate: f64::NAN,
            ..Default::default()
        };
        assert!(generate_log(&TruthPlant::car(), &bad).is_err());
    }
}
