//! TypeScript declarations of the real shapes, appended to the generated `.d.ts`.

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = r#"
/** Error codes carried by thrown `Error`s as `err.code`. */
export type ErrorCode =
  | "EMPTY" | "MISSING_COLUMN" | "NON_NUMERIC" | "NON_FINITE" | "NON_INCREASING_TIME"
  | "DUPLICATE_TIME" | "TOO_FEW_ROWS" | "OUT_OF_RANGE" | "FORMAT" | "INVALID_OPTION"
  | "INVALID_MODEL" | "INVALID_ROUTE" | "NOT_IDENTIFIABLE";

/** An `Error` thrown by ecodrive for bad input. */
export interface EcodriveError extends Error { code: ErrorCode }

/** Numeric series: `Float64Array` in results (length ≥ 8), arrays or typed arrays accepted as input. */
export type Series = Float64Array | number[];

/** Unit of the input u. */
export type InputKind = { kind: "force" } | { kind: "torque"; radius: number } | { kind: "power" };

/** Route in SI units: speedLimit[i] [m/s] applies from x[i] on; slope [rad] at x[i]. */
export interface Route {
  x: Series; speedLimit: Series; slope: Series;
  /** Speed at the start [m/s], default 0. */ startSpeed?: number;
  /** Speed at the end [m/s], default 0. */ endSpeed?: number;
}

/** Truck of case A. */
export interface TruckParams {
  mass: number; radius: number; airDensity: number; dragCoefficient: number;
  frontalArea: number; gravity: number; rollingResistance: number; motorLag: number;
}
/** BMW i3 of case B. */
export interface CarParams {
  mass: number; airDensity: number; dragCoefficient: number; frontalArea: number;
  gravity: number; rollingResistance: number; motorLag: number;
}
/** A truth plant. */
export type TruthPlant = ({ kind: "truck" } & TruckParams) | ({ kind: "car" } & CarParams);

/** A built-in case (`cases()`). */
export interface Case {
  id: "truckA" | "carB" | string; title: string; section: string;
  plant: TruthPlant; route: Route; accelMax: number;
  inputLimits: [number, number]; powerLimits: [number, number] | null;
  slowdowns: number[]; paper: Record<string, unknown>;
}
"#;
