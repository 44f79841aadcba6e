import init, * as eco from "/pkg/ecodrive.js";
await init();
document.getElementById("status").textContent =
  `ecodrive ${eco.version()}: ${eco.cases().map((c) => c.title).join("; ")}`;
