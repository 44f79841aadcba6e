//! TypeScript declarations of the real shapes, appended to the generated `.d.ts`.
//! `scripts/check_dts.py` (run by `make lint`) compares them with the serde shapes of the core
//! types: every serde type that crosses the boundary, its fields (camelCase, optionality,
//! null) and enum variants; `tests/js/` checks the runtime objects against these names.

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = r#"
/** Error codes carried by thrown `Error`s as `err.code`. */
export type ErrorCode =
  | "EMPTY" | "MISSING_COLUMN" | "NON_NUMERIC" | "NON_FINITE" | "NON_INCREASING_TIME"
  | "DUPLICATE_TIME" | "TOO_FEW_ROWS" | "OUT_OF_RANGE" | "FORMAT" | "INVALID_OPTION"
  | "INVALID_MODEL" | "INVALID_ROUTE" | "NOT_IDENTIFIABLE" | "INVALID_TRACK";

/** An `Error` thrown by ecodrive for bad input (never for a solver outcome). */
export interface EcodriveError extends Error { code: ErrorCode }

/** Numeric series: every `Vec<f64>` of a result is a `Float64Array` (of any length, also empty); plain arrays or typed arrays are accepted as input. */
export type Series = Float64Array | number[];

/** Unit of the input u. */
export type InputKind = { kind: "force" } | { kind: "torque"; radius: number } | { kind: "power" };

/** Regressor names of v̇ = Σ θ_i φ_i(u, v, α). */
export type Term = "u" | "u/v" | "1" | "v" | "v2" | "alpha" | "alpha2"
  /** The split power input of the EV preset (traction, regeneration) and the speed-inverse term. */
  | "u+/v" | "u-/v" | "1/v";

/** Drive/regen efficiency (θ7, θ8): P_batt = η · P_mech. */
export interface Efficiency { /** θ7 (default: see `Efficiency`) */ drive: number; /** θ8 (default: see `Efficiency`) */ regen: number }

/**
 * Drive-train losses of a split-power (EV) energy model, with R = v̇ − road-load terms [m/s²]:
 * a braking wheel power vR < 0 is regenerated only at the share min(1, v/regenFadeSpeed), and
 * ohmic·R² [W] is added while moving. Used by the energy prediction and the validation's speed
 * simulation; the planner's convex objective ignores them.
 */
export interface PowerLosses {
  /** Regeneration blend-out speed v_r [m/s] (0: none). */ regenFadeSpeed: number;
  /** Ohmic loss κ [W/(m/s²)²] (0: none). */ ohmic: number;
}

/** A fitted (or known) model v̇ = Σ θ_i φ_i(u, v, α). */
export interface Model {
  terms: Term[]; theta: Series; input: InputKind; efficiency: Efficiency;
  /** First-order input lag T [s], or null. */ inputLag: number | null;
  /** Drive-train losses (only with the split power input `u+/v`, `u-/v`); absent: none. */
  losses?: PowerLosses | null;
}

/** A driving log in SI units. */
export interface Log {
  t: Series; v: Series; u: Series; alpha: Series | null; power: Series | null;
  input: InputKind; warnings: string[];
}

/** Column names of a log file (absent: the reader tries common names, see `LogColumns`). */
export interface LogColumns {
  time?: string; speed?: string; input?: string; alpha?: string; power?: string;
  voltage?: string; current?: string; voltage2?: string; current2?: string; elevation?: string;
  /** Engine speed [rpm; rad/s when the header ends in `_rad_s`] for `powerFromTorqueSpeed`. */ engineSpeed?: string;
}

/** Options of `parseLog` (default: see `LogOptions`). Units left out are taken from header suffixes (`_kmh`, `_ms`, `_kW`, `_pct`), else SI. */
export interface LogOptions {
  columns?: LogColumns;
  timeUnit?: "s" | "ms"; speedUnit?: "m/s" | "km/h" | "mph"; inputKind?: InputKind;
  /** Factor on the input column (e.g. 1000 for kW). */ inputScale?: number;
  slopeUnit?: "rad" | "percent" | "deg" | "fraction"; powerUnit?: "W" | "kW";
  /** Power = currentSign · V · I. */ powerFromVoltageCurrent?: boolean;
  /** Sign of the current that discharges the battery. */ currentSign?: number;
  /** Slope from an elevation column, smoothed over `elevationWindow` m. */
  slopeFromElevation?: boolean; elevationWindow?: number;
  /** Average repeated timestamps with a warning instead of an error. */
  mergeDuplicateTimes?: boolean;
  /** Resample to this rate with an anti-alias filter. */ resampleHz?: number;
  /** Drop leading and trailing standstill. */ trimStandstill?: boolean;
  /** Numbers written with a decimal comma ("3,5"); omitted/null: detected for ";"- or tab-separated CSV. */ decimalComma?: boolean | null;
  format?: "auto" | "csv" | "json";
  /** Input = shaft power T·ω [W] from the torque input column and `columns.engineSpeed` (inputKind power). */
  powerFromTorqueSpeed?: boolean;
}

/** What `inspectLog` finds in a log file before it is read. */
export interface LogInspection {
  format: "csv" | "json";
  /** CSV separator ("," ";" or a tab); null for JSON. */ delimiter: string | null;
  decimalComma: boolean;
  headers: string[];
  /** Data rows. */ rows: number;
  /** The first 5 rows as text, one entry per header. */ preview: string[][];
  /** The header each field resolves to with the reader's candidates (and a loose match by name), null where none. */ columns: { [K in keyof LogColumns]-?: string | null };
  /** "electric" when a battery power column, or voltage and current, exist (fit with the EV preset). */ kind: "electric" | "road";
  /** Reader options for this file (the columns found, power input and V·I or elevation slope where they apply). */ suggested: LogOptions;
  /** Each suggestion and what is missing, in words. */ notes: string[];
}

/** Route in SI units: speedLimit[i] [m/s] applies from x[i] on; slope [rad] at x[i] (default: see `Route`). */
export interface Route {
  x: Series; speedLimit: Series; slope: Series;
  /** Speed at the start [m/s]. */ startSpeed?: number;
  /** Speed at the end [m/s]. */ endSpeed?: number;
  /** Stops strictly inside the route where the vehicle comes to rest (bus stops, stop signs), increasing in x. A number is a stop without dwell; the dwell is part of finalTime. */ stops?: (number | Stop)[];
  /** Traffic signals with fixed timing, increasing in x: a plan crosses each inside a green (see `Plan.signals`). */ signals?: Signal[];
  /** Time windows: position x [m] passed between earliest and latest [s] after departure (either may be null). A window outside the route, closing before it opens or that no plan can meet makes the plan `infeasible` with a `reason`. */
  timeWindows?: TimeWindow[];
  /** Drawing fields of an `ImportedRoute`: accepted, and ignored, by every function that takes a route. */
  format?: RouteFormat; lat?: Series | null; lon?: Series | null; elevation?: Series | null;
  warnings?: RouteWarning[]; track?: TrackSummary | null;
}

/** A stop with dwell and timetable: arrival ≥ arriveAfter, arrival + dwell ≤ departBy [s after departure] (default: see `Stop`). */
export interface Stop { x: number; /** [s] */ dwell?: number; arriveAfter?: number | null; departBy?: number | null }

/** A signal with fixed timing: green on [greenStart + k·cycle, greenStart + k·cycle + greenDuration] for every integer k [s]; red (and yellow) otherwise. */
export interface Signal { x: number; cycle: number; greenStart: number; greenDuration: number }

/** A signal's crossing in a plan: the green it falls in (the nearest one when `onGreen` is false). */
export interface SignalCrossing { index: number; x: number; time: number; greenStart: number; greenEnd: number; onGreen: boolean; speed: number }

/** How a plan chose the green of each signal (a branch and bound over the two greens around each red crossing). */
export interface SignalSearch {
  /** Interior-point solves. */ plans: number; /** Branches closed without a solve. */ pruned: number;
  /** Every branch explored or bounded (false: maxSignalPlans ran out; the plan is the best found). */ complete: boolean;
  /** Energy [J] of the same plan without signals: a lower bound. */ lowerBound: number;
}

/** A format `parseRoute` reads. */
export type RouteFormat = "csv" | "json" | "gpx" | "geojson";

/** What an import changed or assumed. */
export type RouteWarningCode =
  | "POINTS_DROPPED" | "DUPLICATES_MERGED" | "GAPS_FILLED" | "LIMIT_DEFAULTED" | "ELEVATION_MISSING"
  | "ELEVATION_FILLED" | "PARTS_REVERSED" | "PARTS_IGNORED" | "LIMITS_OUTSIDE_ROUTE";

/** A warning of `parseRoute`: `index` is the (first) input point concerned, 0-based in file order. */
export interface RouteWarning { code: RouteWarningCode; index: number | null; message: string }

/** Figures of an imported GPX/GeoJSON track. */
export interface TrackSummary {
  /** Points read. */ points: number; /** Points left after dropping and merging. */ pointsUsed: number;
  /** Node spacing [m]. */ spacing: number; /** Elevation smoothing window [m]. */ elevationWindow: number;
  /** Grade range 100·tan(slope) [%]. */ gradeMinPercent: number; gradeMaxPercent: number;
  /** Grade noise σ [%] per metre of independent elevation noise (0.36 with the default smoothing). */ gradeNoisePercentPerMetre: number;
  /** Sum of rises and of falls of the node elevations [m]. */ elevationGain: number; elevationLoss: number;
}

/** Result of `parseRoute`: a `Route` (pass it to the planner as it is) with its drawing data. */
export interface ImportedRoute extends Route {
  format: RouteFormat;
  /** Latitude / longitude [deg, WGS84] per node; null for CSV/JSON tables. */ lat: Series | null; lon: Series | null;
  /** Elevation [m] per node (not smoothed); null without coordinates or elevation. */ elevation: Series | null;
  warnings: RouteWarning[]; track: TrackSummary | null;
}

/** A time window at a position of a route. */
export interface TimeWindow { x: number; earliest?: number | null; latest?: number | null }

/** Options of `parseRoute` (default: see `RouteOptions`). JSON may also be `{segments: [{from, to?, limitKmh? | limit?}], length?, slope?}`. */
export interface RouteOptions {
  columns?: { x?: string; speedLimit?: string; slope?: string; elevation?: string };
  speedUnit?: "m/s" | "km/h" | "mph"; slopeUnit?: "rad" | "percent" | "deg" | "fraction";
  startSpeed?: number; endSpeed?: number;
  /** Limit [m/s] where the file has none (tables without a limit column; GPX; GeoJSON lines without a usable maxspeed, with a warning). */ constantSpeedLimit?: number;
  /** "auto": `<` → gpx, JSON with a GeoJSON `type` → geojson, other JSON → json, else csv. */ format?: "auto" | RouteFormat;
  /** Stops for the parsed route (a JSON document's own `stops` win). */ stops?: (number | Stop)[];
  /** Signals for the parsed route (a JSON document's own `signals` win). */ signals?: Signal[];
  /** Node spacing [m] of an imported track; GPS fixes closer than min(spacing, 10 m) are merged. */ spacing?: number;
  /** Elevation smoothing window [m] (least-squares gradient over ±window/2); 0 = none. */ elevationWindow?: number;
  /** Longest jump [m] between consecutive points or parts before the track is rejected. */ maxGap?: number;
  /** Speed [m/s] planned where maxspeed is "none". */ unlimitedSpeed?: number;
  /** Speed-limit signs laid over the route by distance: `limit` (in `speedUnit`) from `x` [m] on. */ speedLimits?: { x: number; limit: number }[];
}

/**
 * A physical plant: m v̇ = F(u_m, v) − ½ρ c_d A_f v² − m g (sin α + c_r cos α), T_m u̇_m = u − u_m,
 * battery power η·P_mech (the Rust docs of `PlantParams` give the units and the paper's values).
 */
export interface PlantParams {
  mass: number; airDensity: number; dragCoefficient: number; frontalArea: number;
  gravity: number; rollingResistance: number; motorLag: number;
  /** Input limits [min, max] where generateLog's driver saturates (default: see `PlantParams::truck` / `PlantParams::car`). */ inputLimits?: [number, number];
  /** Battery efficiency (default: see `Efficiency`). */ efficiency?: Efficiency;
}
/** Truck of case A: wheel-torque input through the effective radius [m]. */
export interface TruckParams extends PlantParams { radius: number }
/** BMW i3 of case B: power input. */
export type CarParams = PlantParams;
/**
 * A fitted model as the simulated vehicle: the model's forward equation and input lag, its own
 * energy model for the battery power; `inputLimits` [min, max] bound `generateLog`'s input
 * (absent: unlimited). The closed loop's disturbances divide the mass-proportional coefficients.
 */
export interface ModelPlant { model: Model; inputLimits?: [number, number] | null; }
/** A truth plant: the truck of case A, the car of case B, or a fitted model. */
export type TruthPlant = ({ kind: "truck" } & TruckParams) | ({ kind: "car" } & CarParams)
  | ({ kind: "model" } & ModelPlant);

/** What the paper reports for a case (absent: the paper gives none). */
export interface PaperFigures {
  /** Final times T_f [s] of the energy table (case A). */
  finalTimes?: Series;
  /** Energy at each final time relative to the first (case A). */
  relativeEnergy?: Series;
  /** Upper bound of the θ error [%] (case A). */
  thetaErrorPercentBelow?: number;
  /** Plan energy [kWh] (case B). */
  energyKwh?: number;
  /** Final time [s] (case B). */
  finalTime?: number;
  /** TD3 energy [kWh] (case B). */
  td3EnergyKwh?: number;
}

/** A built-in case (`cases()`). */
export interface Case {
  id: string; title: string; section: string;
  plant: TruthPlant; route: Route; accelMax: number;
  inputLimits: [number, number]; powerLimits: [number, number] | null;
  slowdowns: Series; paper: PaperFigures;
  /** EV-preset options for the case's real logs (`carReal` only: m_eq within ±20 % of 1.9 t, η ≥ 0.7). */
  evPreset?: EvPresetOptions | null;
  /** Reader options of the case's shipped real logs (`carReal` only), as `realLogOptions` gives them. */
  logOptions?: { road: LogOptions; dyno: LogOptions } | null;
  /** The model to plan with when the case has no log to fit (`bus185`: the source's bus, force input). */
  model?: Model;
  /** A recorded run on the route (`bus185`: 3 760 s at 1 Hz): times [s], positions [m], speeds [m/s]. */
  recorded?: { t: Series; x: Series; v: Series };
}

/** Kinds of shipped real log (`realLogOptions`): BEV on the road or the chassis dyno, or the class-4 truck. */
export type RealLogKind = "road" | "dyno" | "truck";

/** Options of `generateLog` (default: see `LogGenOptions`). */
export interface LogGenOptions {
  cycle?: "udds" | "hwfet" | "nedc" | "us06" | "wltc_class3b" | "custom";
  customCycle?: { t: Series; v: Series };
  duration?: number; sampleRate?: number; noiseSpeed?: number; noiseInput?: number; noisePower?: number;
  inputNoise?: "command" | "measurement"; seed?: number;
  slope?: { kind: "caseA" } | { kind: "flat" } | { kind: "sine"; amplitude: number; wavelength: number };
  speedScale?: number; substeps?: number;
}

/** Options of `fitModel` (default: see `FitSpec`). */
export interface FitSpec {
  /** Terms to fit; omitted = automatic selection from all applicable terms. */ terms?: Term[];
  fixed?: { term: Term; value: number }[];
  bounds?: { term: Term; min: number; max: number }[];
  /** First-order input lag T: true, false, or "auto" (a candidate kept when it improves the held-out fit). */ inputLag?: boolean | "auto";
  /** How candidates are compared: "heldOut" (blocked folds in time) or "aic". */ selection?: "heldOut" | "aic";
  /** Number of blocked folds (2…10). */ folds?: number;
  /** Prefer structures whose coefficients have their physical signs. */ physicsChecks?: boolean;
  inputLagGuess?: number; fitEfficiency?: boolean | null; method?: "pem" | "lsq";
  maxIterations?: number; tolerance?: number; minSpeedPowerForm?: number;
  minSpeedForceForm?: number; derivativeWindow?: number;
}

/** Result of `fitModel`. */
export interface FitReport {
  model: Model; terms: Term[]; theta: Series; stderr: Series;
  /** 95 % interval [lo, hi] per term. */ ci95: [number, number][];
  correlation: Series[]; fixed: boolean[]; method: "pem" | "lsq";
  /** 100 (1 − ‖v − v̂‖ / ‖v − mean v‖) */ fitPercent: number; rmse: number; aic: number;
  noiseVariance: number; freeParameters: number; iterations: number;
  status: "converged" | "iterationLimit" | "stalled";
  dropped: { term: Term; reason: string }[];
  samplesUsed: number; samplesExcluded: number; exclusionRule: string; segments: number;
  inputLag: { value: number; stderr: number } | null;
  efficiency: { drive: number; regen: number; driveStderr: number | null; regenStderr: number | null;
    samplesDrive: number; samplesRegen: number; rmse: number; note: string | null } | null;
  /** Simulated speed v̂ at the log's times. */ simulated: Series;
  inverseForm: { name: string; value: number; stderr: number }[];
  /** Reader, physics ("physics: θ[v2] = … violates …") and identifiability ("unidentifiable: …") warnings. */ warnings: string[];
  /** The candidate structures tried, in the order fitted (the selection table). */ candidates: FitCandidate[];
  /** How the structure was chosen, in words. */ selectionRule: string;
  /** Each coefficient against its physical rule. */ physics: { term: Term; value: number; expected: string; ok: boolean }[];
  /** Equivalent mass, road load and grade share implied by θ (null without a positive input coefficient). */
  implied: { equivalentMass: number; massNote: string; roadLoadA: number; roadLoadB: number; roadLoadC: number;
    rollingCoefficient: number; gradeShare: number | null; lossPower: number | null } | null;
  [extra: string]: unknown;
}

/** One row of `FitReport.candidates`. */
export interface FitCandidate {
  terms: Term[]; /** T [s], null without the lag */ inputLag: number | null; freeParameters: number;
  /** In-sample fit % */ fitPercent: number; aic: number;
  /** Held-out fit % (null under selection "aic") */ heldOutFitPercent: number | null; heldOutRmse: number | null;
  /** (H − H_best)/SE */ heldOutExcess: number | null; physical: boolean; violations: string[]; selected: boolean;
}

/** Options of `designController` (default: see `ControllerOptions`). */
export interface ControllerOptions {
  h?: number; rhoI?: number; rhoU?: number; speedMin?: number; speedMax?: number;
  gridPoints?: number; grid?: number[]; inputMin?: number; inputMax?: number;
  antiWindup?: boolean; useSlope?: boolean;
}

/** LQ design at one reference speed. */
export interface GainPoint {
  speed: number; uRef: number; a: number; b: number; phi: number; gamma: number; rhoU: number;
  kp: number; ki: number; ti: number; tiSeconds: number; poles: { re: number; im: number }[];
  closedLoopRadius: number; dareResidual: number; ok: boolean; message: string;
}

/** Outcome of a controller design: the DARE solved at every grid speed, or failed at some (zero gains there; `message` says where). */
export type ControllerStatus = "ok" | "dareFailed";

/** A gain-scheduled PI controller with anti-windup. */
export interface Controller {
  h: number; points: GainPoint[]; rhoI: number; rhoU: number;
  inputMin: number | null; inputMax: number | null; antiWindup: boolean; useSlope: boolean;
  maxClosedLoopRadius: number; maxDareResidual: number; status: ControllerStatus; message: string;
}

/** A reference sampled equidistantly in time. */
export interface Reference { t: Series; x: Series; v: Series; vdot: Series; alpha: Series }

/** Closed-loop disturbances (default: see `Disturbance`). */
export interface Disturbance {
  massFactor?: number; extraMotorLag?: number; unknownSlope?: boolean;
  /** Payload [kg] on top of the plant; a model plant's mass is `vehicleMass` or the one its θ implies. */ payload?: number;
  /** The plant's mass [kg] for `payload` (absent: the plant's own, or the model's implied mass). */ vehicleMass?: number | null;
}

/** Summary of a closed-loop run. */
export interface Metrics {
  /** Battery energy [J] */ energy: number; finalTime: number; distance: number;
  rmsError: number; maxError: number; maxLimitExcess: number;
  /** ‖Δu‖ / ‖u‖ */ feedbackShare: number; saturatedFraction: number;
}

/** A closed-loop trace. */
export interface Trace {
  t: Series; x: Series; v: Series; vRef: Series; u: Series; uRef: Series; du: Series;
  uUnsat: Series; power: Series; energy: Series; limitExcess: Series; metrics: Metrics;
  status: TraceStatus;
}

/** How a closed-loop run ended: the stopping rule met, stopped at 1.5 × the reference duration, or diverged (the trace ends at the last finite sample). */
export type TraceStatus = "completed" | "timeLimit" | "diverged";

/** Options of `robustnessStudy` (default: see `StudyOptions`). */
export interface StudyOptions {
  taus?: Series; msMax?: number; mtMax?: number; h?: number; quGrid?: Series;
  bisectionSteps?: number; samples?: number; episodeLength?: number; explorationNoise?: number;
  initialStateStd?: number; seed?: number; initialGain?: [number, number];
  maxIterations?: number; tolerance?: number;
}

/** One τ of the robustness study (null where no feasible design was found). */
export interface StudyRow {
  tau: number; riseTimeModelFree: number | null; riseTimeModelBased: number | null;
  quModelFree: number | null; quModelBased: number | null;
  msModelFree: number | null; mtModelFree: number | null; msModelBased: number | null; mtModelBased: number | null;
  gainModelFree: [number, number] | null; gainModelBased: [number, number] | null;
  statusModelFree: LqrlStatus | null; paperModelFree: number | null; paperModelBased: number | null;
}

/** How the model-free policy iteration (LQ-RL) ended. */
export type LqrlStatus = "converged" | "maxIterations" | "diverged" | "nonConvexQ" | "singular";

/** Result of `robustnessStudy`. */
export interface Study { rows: StudyRow[]; settings: Required<StudyOptions> }
/** Limits of a plan. `accelMax` [m/s²] is required; input [unit of u] and mechanical power [W] limits optional. */
export interface Limits {
  accelMax: number; inputMin?: number | null; inputMax?: number | null;
  powerMin?: number | null; powerMax?: number | null;
}

/** Formulation: "spatial" (the default method: node kinetic energies, exact kinetic energy and efficiency step, structured interior-point method), "temporal" (the paper's SQP), "reference" (the spatial problem on Clarabel, force/torque models). */
export type Method = "spatial" | "temporal" | "reference";

/** Interior-point settings of the spatial method (default: see `IpmSettings`). */
export interface IpmSettings {
  maxIterations?: number; tolerance?: number; toleranceDual?: number; stepFraction?: number;
  toleranceReduced?: number;
}

/** Options of `planSpeed` (default: see `PlanOptions`; `gamma`, `tolerance` and `maxIterations` are the temporal SQP's). */
export interface PlanOptions {
  /** T_f [s]; omitted = the minimum time. */ finalTime?: number;
  limits: Limits; objective?: "energy" | "pseudoPower"; method?: Method;
  spacing?: number; gamma?: number | null; tolerance?: number; maxIterations?: number;
  /** Also solve the Clarabel reference and report the gap: the certificate of the spatial method (or its convex relaxation, with power limits or a `v` term). */ reference?: boolean;
  /** Spatial method: interior-point settings. */ ipm?: IpmSettings;
  /** Spatial method: node speeds [m/s] to start from (a previous plan's `nodeSpeed` on the same grid, e.g. for a new final time); ignored when the length differs. */ warmStart?: Series | null;
  /** Routes with signals: the most interior-point solves the choice of greens may take. */ maxSignalPlans?: number;
  /** Payload [kg] on top of the vehicle the model describes (negative: unloaded); the plan reports `payload`. */ payload?: number | null;
  /** The vehicle's mass [kg] for `payload` (absent: the mass the model implies: 1/θ_u for force, 1/(θ_u R) for torque, m/η = 1/θ_u for power, 1/√(θ⁺θ⁻) for the EV preset). */ vehicleMass?: number | null;
}

/** Solver outcome of a plan: never an exception. */
export type PlanStatus = "optimal" | "infeasible" | "iterationLimit" | "numericalError";

/** A speed plan on fixed positions x_0 … x_N (segment values v, vdot, u, power have N entries). */
export interface Plan {
  status: PlanStatus; method: Method; finalTime: number;
  /** Why the plan is infeasible (or why the solver stopped), in words. */ reason: string | null;
  /** Node speeds [m/s] (N + 1) of a spatial plan: constant acceleration between them; null for the temporal method. */ nodeSpeed: Series | null;
  /** T_min [s] (always given when `status` is "infeasible"). */ minTime: number | null;
  x: Series; t: Series; v: Series; vdot: Series; u: Series; power: Series;
  /** Battery energy [J], with an EV model's drive-train losses */ energy: number; /** [W] */ peakPower: number;
  /** The part of `energy` [J] the drive-train losses add (booked after the optimisation, which minimises the lossless energy); null: the model has none. */
  lossEnergy: number | null;
  iterations: number; constraintViolation: number; solveTimeMs: number;
  reference: { energy: number; finalTime: number; gap: number } | null;
  /** Dwell [s] per node (N + 1; arrival t[j], departure t[j] + dwell[j]); absent when no stop has a dwell. */ dwell?: Series;
  /** Each signal's crossing (routes with signals). */ signals?: SignalCrossing[];
  /** How the greens were chosen (routes with signals). */ signalSearch?: SignalSearch;
  /** The payload the plan was made for. */ payload?: { payload: number; vehicleMass: number; massFactor: number; assumption: string };
}

/** Result of `minimumTime`. */
export interface MinTime { time: number; plan: Plan }

/** Options of `sweepFinalTime` (default: see `SweepOptions`; the default slowdowns are the paper's table). */
export interface SweepOptions {
  slowdowns?: number[]; limits: Limits; spacing?: number;
  objective?: "energy" | "pseudoPower"; reference?: boolean; method?: Method;
}

/** One final time of a sweep. */
export interface SweepRow {
  slowdown: number; finalTime: number; status: PlanStatus; energy: number; energyKwh: number;
  relativeEnergy: number; peakPower: number; peakPowerReduction: number; iterations: number;
  solveTimeMs: number; gap: number | null; plan: Plan;
}

/** Result of `sweepFinalTime`. */
export interface Sweep { minTime: number; rows: SweepRow[] }

/** Arguments of `simulate`: a `plan` (resampled at the control step, needs `route`) or a `reference` (default: see `SimRequest`; the smoothing's `DEFAULT_SMOOTHING`). */
export interface SimulateArgs {
  plant: TruthPlant; model: Model; controller: Controller;
  plan?: Plan; reference?: Reference; route?: Route;
  /** Control step [s] (absent: the controller's h). */ dt?: number;
  /** RK4 steps per control step (1 … 1000; raise it for plants with time constants below ~0.2 s). */ substeps?: number;
  /** σ of the speed measurement [m/s]. */ noiseSpeed?: number;
  seed?: number; disturbance?: Disturbance;
  /** Smoothing window [s] applied to a `plan`'s reference (0 = none). */ smoothing?: number;
}

/**
 * Options of `fitEv`, the electric-vehicle preset (battery-power input, split drive/regen,
 * auxiliaries, road load A + B v + C v²); default: see `EvPresetOptions`.
 */
export interface EvPresetOptions {
  /** Least equivalent mass [kg]. */ massMin?: number; /** Largest equivalent mass [kg]. */ massMax?: number;
  /** Least η_d in (0, 1]. */ driveEfficiencyMin?: number; /** Least η_r in (0, 1]. */ regenEfficiencyMin?: number;
  /** Largest auxiliary power [W]. */ auxPowerMax?: number;
  /** Bounds of c_r = A/(m_eq g). */ rollingMin?: number; rollingMax?: number;
  /** Largest B [N/(m/s)]. */ linearMax?: number;
  /** Bounds of C = ½ρ c_d A_f [N/(m/s)²]. */ dragMin?: number; dragMax?: number;
  /** Include B v. */ linearTerm?: boolean;
  /** Fixed θ_α = −g m/m_eq [m/s²] (< 0). */ gradeCoefficient?: number;
  /** Fit θ_α in [gradeCoefficient, 0] on a log with a slope: a check of the elevation (physics.gradeShare). */ fitGrade?: boolean;
  /** Known equivalent mass [kg] for the implied efficiencies. */ mass?: number | null;
  maxIterations?: number;
  /** Known auxiliary power [W]. */ auxPower?: number | null;
  /** Standstill speed [m/s] for the auxiliary-power estimate. */ standstillSpeed?: number;
  minStandstillSamples?: number;
  /** "power": PEM, then fit the measured battery power; "speed": PEM only. */ objective?: "power" | "speed";
  /** Largest regeneration blend-out speed v_r [m/s]. */ regenFadeMax?: number;
  /** Largest ohmic-loss coefficient κ [W/(m/s²)²]. */ ohmicMax?: number;
  /** Half-width [s] of the v̇ window of the power fit. */ derivativeWindow?: number | null;
}

/** Physical quantities implied by an EV-preset model. */
export interface EvPhysics {
  /** m_eq [kg] (given, or 1/√(θ⁺θ⁻) under η_d = η_r). */ equivalentMass: number;
  /** m_eq/η_d [kg]. */ massOverDriveEfficiency: number; /** η_r m_eq [kg]. */ massTimesRegenEfficiency: number;
  /** η_d η_r. */ roundTripEfficiency: number; driveEfficiency: number; regenEfficiency: number;
  /** A [N] */ roadLoadA: number; /** B [N/(m/s)] */ roadLoadB: number; /** C [N/(m/s)²] */ roadLoadC: number;
  /** A/(m_eq g) */ rollingCoefficient: number; /** P_aux [W] */ auxPower: number;
  /** v_r [m/s] */ regenFadeSpeed: number; /** κ [W/(m/s²)²] */ ohmicLoss: number;
  /** κ/m_eq² [W/N²] */ ohmicCoefficient: number;
  /** How m_eq and the efficiencies were separated. */ assumption: string;
  /** θ_α/gradeCoefficient when fitGrade fitted it (share of the elevation's grade force the speed data support), else null. */ gradeShare: number | null;
}

/** Summary of the power-domain refinement of `fitEv`. */
export interface PowerFit {
  /** RMS of u − P̂ [W] */ rmse: number; /** at the PEM start [W] */ rmseStart: number;
  auxPower: number; regenFadeSpeed: number; ohmicLoss: number; derivativeWindow: number;
  samplesUsed: number; iterations: number; status: "converged" | "iterationLimit" | "stalled";
}

/** Result of `fitEv`. Predict energy with `model` and `derivativeWindow` (pass it to `validateModel`). */
export interface EvFit {
  /** The PEM fit (fit %, covariance, status). */ report: FitReport;
  /** The model to predict with (split power input, losses, grade term). */ model: Model;
  physics: EvPhysics; auxPowerSource: string; powerFit: PowerFit | null;
  /** Half-width [s] of the v̇ window the model was fitted with. */ derivativeWindow: number;
  /** Windows tried and their power RMS, [window s, RMS W]. */ derivativeWindowSearch: [number, number][];
}

/** Options of `validateModel` (default: see `ValidationOptions`). */
export interface ValidationOptions {
  /** Largest lag of the correlation tests [samples], 1…1000. */ maxLag?: number;
  /** Half-width [s] of the v̇ fit of the energy metric (use `EvFit.derivativeWindow`). */ derivativeWindow?: number;
  /** Power form: measured speeds below this [m/s] split the simulation into runs. */ minSpeedPowerForm?: number;
}

/** A correlation test with the 95 % band 1.96/√N of the whiteness hypothesis. */
export interface CorrelationTest {
  lags: number[]; values: Series; band: number;
  /** Lags outside the band. */ outside: number; maxAbs: number;
  /** At most 5 % of the lags outside the band. */ passes: boolean;
}

/** Battery energy predicted by a model for a trace, with the measured one when the log has power. */
export interface EnergyPrediction {
  predictedKwh: number; tractionKwh: number; regenKwh: number;
  measuredKwh: number | null; measuredTractionKwh: number | null; measuredRegenKwh: number | null;
  /** 100 (predicted − measured)/|measured| */ errorPercent: number | null;
  /** [s] */ duration: number; /** Predicted battery power [W] at every sample. */ power: Series;
}

/** Result of `validateModel`. */
export interface ValidationReport {
  /** Simulated-speed fit % */ fitPercent: number; /** [m/s] */ rmse: number;
  samplesUsed: number; segments: number; energy: EnergyPrediction;
  /** τ = 1…M */ residualAutocorrelation: CorrelationTest;
  /** τ = −M…M */ inputCrossCorrelation: CorrelationTest;
  /** Simulated speed [m/s] at every sample. */ simulated: Series; warnings: string[];
}

/** A log with a name, for `crossValidate`. */
export interface NamedLog { name: string; log: Log }

/** The EV-preset fit on one training log of `crossValidate` (null fields where it failed). */
export interface TrainingFit {
  name: string; fitPercent: number | null; status: "converged" | "iterationLimit" | "stalled" | null;
  physics: EvPhysics | null; derivativeWindow: number | null; error: string | null;
  /** The code of that error. */ errorCode: ErrorCode | null;
}

/** One (train, test) cell of `crossValidate`. */
export interface CrossValidationCell {
  train: string; test: string; fitPercent: number | null; energyErrorPercent: number | null;
  predictedKwh: number | null; measuredKwh: number | null; residualsWhite: boolean | null;
  /** Why the test failed, if it did. */ error: string | null;
  /** The code of that error. */ errorCode: ErrorCode | null;
}

/** Result of `crossValidate`: cells train-major. */
export interface CrossValidation { names: string[]; fits: TrainingFit[]; cells: CrossValidationCell[] }
/** Options of `tripFromLog` (default: see `TripOptions`). */
export interface TripOptions {
  segmentLength?: number; limitStepKmh?: number; minLimitKmh?: number; slopeSpacing?: number;
  stops?: boolean; minStopTime?: number; minStopGap?: number;
}

/** A recorded trip as a route (`tripFromLog`): pass `segments`, `slope` and `stops` to `parseRoute` as a JSON document. */
export interface Trip {
  /** Speed-limit segments [m, m, km/h] enclosing the recorded speed. */ segments: { from: number; to: number; limitKmh: number }[];
  /** Slope points [x m, α rad]. */ slope: [number, number][];
  /** Where the vehicle came to rest [m]. */ stops: Series;
  /** ∫v dt [m] */ distance: number; /** [s] */ duration: number; /** Time at rest [s]. */ dwellTime: number;
  /** duration − dwellTime [s]: the final time of a plan over the trip. */ movingTime: number;
  /** Recorded battery energy ∫P dt [J] (null: no power column). */ recordedEnergy: number | null;
  /** The same while moving [J]. */ recordedMovingEnergy: number | null;
  /** Position [m] and speed [m/s] at every sample. */ observedX: Series; observedV: Series;
}
"#;
