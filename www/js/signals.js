// Traffic signals and stops as the distance–time diagram draws them. Pure functions (no DOM, no
// store), so the e2e tests import this module in Node as well.
//
// A signal {x, cycle, greenStart, greenDuration} [m, s, s, s] is green during
// [greenStart + k·cycle, greenStart + k·cycle + greenDuration] for every integer k (negative k
// too) and red otherwise.

/**
 * The red phases of `signal` that overlap [t0, t1], clipped to it: [[from, to], …] [s], in
 * increasing time. A green as long as the cycle (or longer) leaves no red; a green of zero or
 * less is red all the time.
 */
export function redPhases(signal, t0, t1) {
  const { cycle, greenStart, greenDuration } = signal;
  if (!(t1 > t0)) return [];
  if (!(cycle > 0) || !Number.isFinite(cycle) || !Number.isFinite(greenStart) || !Number.isFinite(greenDuration)) {
    throw new Error(`signal at ${signal.x} m: cycle, greenStart and greenDuration must be numbers with cycle > 0`);
  }
  if (greenDuration >= cycle) return [];
  if (greenDuration <= 0) return [[t0, t1]];
  const out = [];
  // Red of cycle k: [greenStart + k·cycle + greenDuration, greenStart + (k + 1)·cycle].
  const k0 = Math.floor((t0 - greenStart - greenDuration) / cycle) - 1;
  for (let k = k0; ; k++) {
    const a = greenStart + k * cycle + greenDuration;
    const b = greenStart + (k + 1) * cycle;
    if (a >= t1) break;
    if (b <= t0) continue;
    out.push([Math.max(a, t0), Math.min(b, t1)]);
  }
  return out;
}

/** Whether `signal` shows green at time `t` [s] (the ends of a green count as green). */
export function isGreen(signal, t) {
  const { cycle, greenStart, greenDuration } = signal;
  if (greenDuration >= cycle) return true;
  if (greenDuration <= 0) return false;
  const phase = (((t - greenStart) % cycle) + cycle) % cycle;
  return phase <= greenDuration;
}

/** A stop entry (a number or {x, dwell, arriveAfter?, departBy?}) as {x, dwell, arriveAfter, departBy}. */
export function stopEntry(s) {
  if (typeof s === "number") return { x: s, dwell: 0, arriveAfter: null, departBy: null };
  return { x: s.x, dwell: s.dwell ?? 0, arriveAfter: s.arriveAfter ?? null, departBy: s.departBy ?? null };
}

/**
 * The planned trajectory as drawn points [[t, x], …]: the vehicle reaches node j at t[j] and
 * leaves it at t[j] + dwell[j] (a hold in the diagram); `dwell` may be absent (no dwell).
 */
export function trajectory(plan) {
  const pts = [];
  const { t, x } = plan;
  const dwell = plan.dwell ?? null;
  for (let j = 0; j < x.length; j++) {
    pts.push([t[j], x[j]]);
    const d = dwell ? dwell[j] : 0;
    if (d > 0) pts.push([t[j] + d, x[j]]);
  }
  return pts;
}

/** The time [s] at which the trajectory `pts` ([[t, x], …], x non-decreasing) first reaches `x`. */
export function timeAt(pts, x) {
  if (!pts.length) return null;
  if (x <= pts[0][1]) return pts[0][0];
  for (let i = 1; i < pts.length; i++) {
    const [ta, xa] = pts[i - 1], [tb, xb] = pts[i];
    if (xb >= x) return xb === xa ? ta : ta + ((x - xa) / (xb - xa)) * (tb - ta);
  }
  return null;
}

/** Whether time `t` lies strictly inside one of the `bands` ([[from, to], …]), with a tolerance `tol` [s]. */
export function insideBands(bands, t, tol = 1e-6) {
  return bands.some(([a, b]) => t > a + tol && t < b - tol);
}
