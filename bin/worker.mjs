// A batch worker of `ecodrive batch`: its own wasm instance (the import of jobs.mjs instantiates
// the package's Node entry in this thread), one job at a time from the main thread.
import { parentPort, workerData } from "node:worker_threads";
import { runJob, errorData } from "./jobs.mjs";

const cache = new Map();
parentPort.on("message", ({ index, text }) => {
  try {
    parentPort.postMessage({ index, result: runJob(text, workerData, cache) });
  } catch (e) {
    const error = errorData(e);
    // A trap inside wasm (INTERNAL) may leave the instance unusable: the main thread replaces
    // this worker with a fresh one.
    parentPort.postMessage({ index, error, fatal: error.code === "INTERNAL" });
  }
});
