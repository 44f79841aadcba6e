// What both bundled consumers run (and the test runs in Node to compare): fit the case A truck
// on a generated log, then plan case A at 2.56 % above T_min on a 50 m grid.
export function planCaseA(eco) {
  const truck = eco.cases().find((c) => c.id === "truckA");
  const log = eco.generateLog(truck.plant, { cycle: "us06", duration: 300, seed: 1 });
  const fit = eco.fitModel(log, { inputLag: true });
  const limits = { accelMax: truck.accelMax, inputMin: truck.inputLimits[0], inputMax: truck.inputLimits[1] };
  const tmin = eco.minimumTime(truck.route, fit.model, limits, 50).time;
  const plan = eco.planSpeed(truck.route, fit.model, { finalTime: 1.0256 * tmin, limits, spacing: 50 });
  return { version: eco.version(), status: plan.status, energy: plan.energy, finalTime: plan.finalTime, tmin, segments: plan.v.length };
}

/** Runs planCaseA and puts the result (or the error) on the page for the test to read. */
export function report(eco) {
  try {
    document.body.dataset.result = JSON.stringify(planCaseA(eco));
  } catch (e) {
    document.body.dataset.result = JSON.stringify({ error: String(e), code: e.code ?? null });
  }
}
