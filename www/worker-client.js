// Promise wrapper around the Web Worker; restarts the worker if its wasm instance dies.
export class Engine {
  /** The worker starts at the first call (an engine that is never used costs nothing). */
  constructor() { this.seq = 0; this.pending = new Map(); this.worker = null; }

  spawn() {
    this.worker = new Worker(new URL("./worker.js", import.meta.url), { type: "module" });
    this.worker.onmessage = (ev) => {
      const { id, ok, result, error, progress } = ev.data;
      const p = this.pending.get(id);
      if (!p) return;
      if (progress) { p.onProgress?.(progress.done, progress.total); return; }
      this.pending.delete(id);
      if (ok) p.resolve(result);
      else {
        if (error.code === "INTERNAL" && /unreachable|RuntimeError/.test(error.message)) this.restart();
        p.reject(Object.assign(new Error(error.message), { code: error.code }));
      }
    };
    this.worker.onerror = (e) => this.rejectAll(e.message || "worker failed", "INTERNAL");
  }

  rejectAll(message, code) {
    for (const p of this.pending.values()) p.reject(Object.assign(new Error(message), { code }));
    this.pending.clear();
  }

  restart() { this.worker?.terminate(); this.spawn(); }

  /** Stops whatever the worker is computing (a wasm call cannot be interrupted otherwise): every
   * pending call rejects with code "CANCELLED", and the next call starts a fresh worker. */
  cancel() {
    this.worker?.terminate();
    this.worker = null;
    this.rejectAll("cancelled", "CANCELLED");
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
