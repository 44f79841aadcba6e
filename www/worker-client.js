// Promise wrapper around the Web Worker. A worker that dies (a trap inside its wasm instance, an
// uncaught error, closed or killed by the browser) is noticed, its pending calls reject with
// code "WORKER_DIED" (the trapping call with "WASM_TRAP"), a new worker is started and
// `Engine.onCrash(engine, reason, restarted)` is told, so the page can say so.
let engines = 0;
const MAX_FAILURES = 3;

export class Engine {
  /** The worker starts at the first call (an engine that is never used costs nothing). `name`
   * says what it computes, in words. */
  constructor(name = "computation") {
    this.name = name; this.id = ++engines; this.gen = 0;
    this.seq = 0; this.pending = new Map(); this.worker = null;
    this.failures = 0; // deaths since the last answer: a worker that never starts is not restarted forever
    this.crashes = 0;
  }

  spawn() {
    const gen = ++this.gen;
    const w = new Worker(new URL("./worker.js", import.meta.url), { type: "module" });
    this.worker = w;
    w.onmessage = (ev) => {
      const { id, ok, result, error, progress, held } = ev.data;
      if (held) { this.watch(w, held); return; }
      const p = this.pending.get(id);
      if (!p) return;
      if (progress) { p.onProgress?.(progress.done, progress.total); return; }
      this.pending.delete(id);
      if (ok) { this.failures = 0; p.resolve(result); return; }
      const trap = error.code === "WASM_TRAP" || (error.code === "INTERNAL" && /unreachable|RuntimeError/.test(error.message));
      p.reject(Object.assign(new Error(trap ? `the computation trapped inside WebAssembly (${error.message})` : error.message), { code: trap ? "WASM_TRAP" : error.code }));
      if (trap) this.died(w, `a trap inside WebAssembly: “${error.message}”`);
      else this.failures = 0;
    };
    w.onerror = (e) => { e.preventDefault(); this.died(w, e.message ? `an error in the worker: ${e.message}` : "the worker failed to run"); };
    // The worker holds a Web Lock while it lives; the page asks for the same lock and gets it
    // only when the worker is gone (closed itself, killed, terminated).
    if (globalThis.navigator?.locks) w.postMessage({ id: 0, op: "__hold", args: [`ecodrive-worker-${this.id}-${gen}-${Math.random().toString(36).slice(2)}`] });
  }

  watch(w, lock) {
    navigator.locks.request(lock, () => { this.died(w, "the worker stopped"); });
  }

  /** `w` is gone or unusable: reject what waited for it, start another, tell the page. */
  died(w, reason) {
    if (this.worker !== w) return; // one this engine ended itself (cancel, restart), or already handled
    this.worker = null;
    w.terminate();
    this.failures++;
    this.crashes++;
    this.rejectAll(`the ${this.name} stopped unexpectedly (${reason})`, "WORKER_DIED");
    const restarted = this.failures < MAX_FAILURES;
    if (restarted) this.spawn();
    Engine.onCrash?.(this, reason, restarted);
  }

  rejectAll(message, code) {
    for (const p of this.pending.values()) p.reject(Object.assign(new Error(message), { code }));
    this.pending.clear();
  }

  restart() { const w = this.worker; this.worker = null; w?.terminate(); this.spawn(); }

  /** Stops whatever the worker is computing (a wasm call cannot be interrupted otherwise): every
   * pending call rejects with code "CANCELLED", and the next call starts a fresh worker. */
  cancel() {
    const w = this.worker;
    this.worker = null;
    w?.terminate();
    this.rejectAll("cancelled", "CANCELLED");
  }

  /** Test hook: ends the worker as a crash would. `how`: "close" (the worker closes itself),
   * "throw" (an uncaught error in it), "trap" (a wasm trap inside a call), "terminate" (the
   * browser kills it). Resolves at once for the first three; the page notices as it would. */
  crash(how) {
    if (!this.worker) this.spawn();
    if (how === "terminate") { this.worker.terminate(); return Promise.resolve(); }
    const r = this.call("__crash", [how]);
    r.catch(() => {});
    return Promise.resolve();
  }

  /** Runs `op(...args)` of the ecodrive package in the worker. */
  call(op, args, onProgress) {
    if (!this.worker) this.spawn();
    const id = ++this.seq;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress });
      this.worker.postMessage({ id, op, args });
    });
  }
}

/**
 * Latest request wins, for inputs that fire faster than the work they start (a slider): at most
 * one request runs and at most one waits. A new request replaces the waiting one, whose promise
 * resolves to null without ever reaching the worker; a result whose request was superseded while
 * it ran also resolves to null (discarded). `make()` builds the request when it is sent, so it
 * sees the state (e.g. the warm start) left by the previous result; `send(req)` returns the
 * work's promise; `onResult(result, req)` sees every result, current or superseded, before the
 * next request is sent.
 */
export class Latest {
  constructor(send, onResult) {
    this.send = send; this.onResult = onResult;
    this.seq = 0; this.running = false; this.waiting = null;
    this.stats = { requested: 0, sent: 0, dropped: 0, discarded: 0 };
  }

  request(make) {
    const seq = ++this.seq;
    this.stats.requested++;
    return new Promise((resolve, reject) => {
      if (this.waiting) { this.stats.dropped++; this.waiting.resolve(null); }
      this.waiting = { seq, make, resolve, reject };
      if (!this.running) this.next();
    });
  }

  async next() {
    while (this.waiting) {
      const w = this.waiting;
      this.waiting = null;
      this.running = true;
      this.stats.sent++;
      try {
        const req = w.make();
        const result = await this.send(req);
        this.onResult?.(result, req);
        if (w.seq === this.seq) w.resolve(result);
        else { this.stats.discarded++; w.resolve(null); }
      } catch (e) {
        if (w.seq === this.seq) w.reject(e);
        else { this.stats.discarded++; w.resolve(null); }
      }
    }
    this.running = false;
  }
}
