// All heavy work runs here, off the page's main thread. Messages: {id, op, args} in;
// {id, ok, result} | {id, ok: false, error: {message, code}} | {id, progress: {done, total}} out.
// Housekeeping operations: "__hold" takes a Web Lock for the worker's lifetime (the page
// learns of the worker's end, whatever its cause, when the lock is released), "__crash"
// ends the worker on purpose and "__memory" answers the size of its wasm memory [bytes] (the
// page's debug hooks, used by the e2e tests and benches/page_long.mjs).
import init, * as eco from "/pkg/ecodrive.js";

const ready = init();

// Operations that take a progress callback, with the number of arguments before it.
const PROGRESS = { sweepFinalTime: 3, fitModel: 2, fitEv: 2 };

// A WebAssembly module whose one function traps (`unreachable`): a real wasm RuntimeError.
const TRAP = new Uint8Array([0, 97, 115, 109, 1, 0, 0, 0, 1, 4, 1, 96, 0, 0, 3, 2, 1, 0, 7, 5, 1, 1, 102, 0, 0, 10, 5, 1, 3, 0, 0, 11]);

function crash(how) {
  if (how === "close") self.close();
  else if (how === "throw") setTimeout(() => { throw new Error("debug crash: an uncaught error in the worker"); });
  else if (how === "trap") new WebAssembly.Instance(new WebAssembly.Module(TRAP)).exports.f();
  else throw Object.assign(new Error(`unknown crash ${how}`), { code: "INTERNAL" });
}

self.onmessage = async (ev) => {
  const { id, op, args } = ev.data;
  if (op === "__hold") {
    navigator.locks?.request(args[0], () => { self.postMessage({ held: args[0] }); return new Promise(() => {}); });
    return;
  }
  try {
    if (op === "__crash") { crash(args[0]); return; }
    if (op === "__memory") { self.postMessage({ id, ok: true, result: (await ready).memory.buffer.byteLength }); return; }
    await ready;
    if (typeof eco[op] !== "function") throw Object.assign(new Error(`unknown operation ${op}`), { code: "INTERNAL" });
    let result;
    if (PROGRESS[op] !== undefined) {
      // The progress callback is the last argument after the operation's own (padded).
      const own = args.slice(0, PROGRESS[op]);
      while (own.length < PROGRESS[op]) own.push(undefined);
      result = eco[op](...own, (done, total) => self.postMessage({ id, progress: { done, total } }));
    } else {
      result = eco[op](...args);
    }
    self.postMessage({ id, ok: true, result });
  } catch (e) {
    // A trap inside WebAssembly (a panic, an out-of-bounds access) leaves the instance unusable.
    const trap = e instanceof WebAssembly.RuntimeError;
    self.postMessage({ id, ok: false, error: { message: String(e?.message ?? e), code: trap ? "WASM_TRAP" : e?.code ?? "INTERNAL" } });
  }
};
