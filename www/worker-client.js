// Promise wrapper around the Web Worker; restarts the worker if its wasm instance dies.
export class Engine {
  constructor() { this.seq = 0; this.pending = new Map(); this.spawn(); }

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
    this.worker.onerror = (e) => {
      for (const p of this.pending.values()) p.reject(Object.assign(new Error(e.message || "worker failed"), { code: "INTERNAL" }));
      this.pending.clear();
    };
  }

  restart() { this.worker.terminate(); this.spawn(); }

  /** Runs `op(...args)` of the ecodrive package in the worker. */
  call(op, args, onProgress) {
    const id = ++this.seq;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress });
      this.worker.postMessage({ id, op, args });
    });
  }
}
