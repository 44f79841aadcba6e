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
