// All heavy work runs here, off the page's main thread. Messages: {id, op, args} in;
// {id, ok, result} | {id, ok: false, error: {message, code}} | {id, progress: {done, total}} out.
import init, * as eco from "/pkg/ecodrive.js";

const ready = init();

self.onmessage = async (ev) => {
  const { id, op, args } = ev.data;
  try {
    await ready;
    if (typeof eco[op] !== "function") throw Object.assign(new Error(`unknown operation ${op}`), { code: "INTERNAL" });
    let result;
    if (op === "sweepFinalTime") {
      result = eco.sweepFinalTime(...args, (done, total) => self.postMessage({ id, progress: { done, total } }));
    } else {
      result = eco[op](...args);
    }
    self.postMessage({ id, ok: true, result });
  } catch (e) {
    self.postMessage({ id, ok: false, error: { message: String(e?.message ?? e), code: e?.code ?? "INTERNAL" } });
  }
};
