// A sample consumer of the package's typings: `tsc -p tests/js` must accept it (no `any`).
import init, * as eco from "../../pkg/ecodrive.js";

export async function main(csv: string): Promise<string> {
  await init();
  const truck: eco.Case | undefined = eco.cases().find((c: eco.Case) => c.id === "truckA");
  if (!truck) throw new Error("no truck case");
  let log: eco.Log;
  try {
    log = eco.parseLog(csv, { inputKind: { kind: "torque", radius: 0.1 }, speedUnit: "km/h" });
  } catch (e) {
    const err = e as eco.EcodriveError;
    const code: eco.ErrorCode = err.code;
    return `${code}: ${err.message}`;
  }
  const fit: eco.FitReport = eco.fitModel(log, { inputLag: true });
  const limits: eco.Limits = { accelMax: truck.accelMax, inputMin: truck.inputLimits[0], inputMax: truck.inputLimits[1] };
  const tmin: eco.MinTime = eco.minimumTime(truck.route, fit.model, limits);
  const plan: eco.Plan = eco.planSpeed(truck.route, fit.model, { finalTime: tmin.time * 1.05, limits });
  if (plan.status === "infeasible") return `needs at least ${plan.minTime} s`;
  const ctrl: eco.Controller = eco.designController(fit.model, { inputMin: -4000, inputMax: 4000 });
  const trace: eco.Trace = eco.simulate({ plant: truck.plant, model: fit.model, controller: ctrl, plan, route: truck.route });
  const sweep: eco.Sweep = eco.sweepFinalTime(truck.route, fit.model, { limits }, (done: number, total: number) => void [done, total]);
  const study: eco.Study = eco.robustnessStudy({ taus: [0.1] });
  const row: eco.StudyRow = study.rows[0];
  return `${trace.metrics.energy} ${sweep.rows.length} ${row.riseTimeModelBased ?? "none"} ${eco.version()}`;
}

export function electric(roadCsv: string, dynoCsv: string): string {
  const real: eco.Case | undefined = eco.cases().find((c: eco.Case) => c.id === "carReal");
  const kind: eco.RealLogKind = "road";
  const roadOpts: eco.LogOptions = eco.realLogOptions(kind);
  const dynoOpts: eco.LogOptions = real?.logOptions?.dyno ?? eco.realLogOptions("dyno");
  const road: eco.Log = eco.parseLog(roadCsv, roadOpts);
  const dyno: eco.Log = eco.parseLog(dynoCsv, dynoOpts);
  const preset: eco.EvPresetOptions = real?.evPreset ?? { massMin: 1500, massMax: 2300, objective: "power" };
  const fit: eco.EvFit = eco.fitEv(road, preset);
  const p: eco.EvPhysics = fit.physics;
  const opts: eco.ValidationOptions = { derivativeWindow: fit.derivativeWindow, maxLag: 20 };
  const v: eco.ValidationReport = eco.validateModel(fit.model, dyno, opts);
  const e: eco.EnergyPrediction = v.energy;
  const white: eco.CorrelationTest = v.residualAutocorrelation;
  const logs: eco.NamedLog[] = [{ name: "road", log: road }, { name: "dyno", log: dyno }];
  const cv: eco.CrossValidation = eco.crossValidate(logs, preset, { maxLag: 10 });
  const cell: eco.CrossValidationCell | undefined = cv.cells[0];
  const tf: eco.TrainingFit = cv.fits[0];
  const pf: eco.PowerFit | null = fit.powerFit;
  return `${p.equivalentMass} ${p.roadLoadA} ${e.errorPercent ?? "none"} ${white.passes} ${cell?.energyErrorPercent ?? "none"} ${tf.physics?.auxPower ?? "none"} ${pf?.rmse ?? 0}`;
}

export function imported(gpxText: string, model: eco.Model): string {
  const r: eco.ImportedRoute = eco.parseRoute(gpxText, { format: "gpx", spacing: 10, speedLimits: [{ x: 0, limit: 50 }], speedUnit: "km/h" });
  const codes: eco.RouteWarningCode[] = r.warnings.map((w: eco.RouteWarning) => w.code);
  const track: eco.TrackSummary | null = r.track;
  const plan: eco.Plan = eco.planSpeed(r, model, { limits: { accelMax: 1 } });
  return `${r.lat?.length ?? 0} ${codes.join()} ${track?.gradeMaxPercent ?? "flat"} ${plan.status}`;
}
