// What the user entered survives a reload: kept in localStorage (never sent anywhere).
const KEY = "ecodrive.state.v1";

export function loadState() {
  try { return JSON.parse(localStorage.getItem(KEY) ?? "{}") ?? {}; } catch { return {}; }
}

export function saveState(st) {
  try { localStorage.setItem(KEY, JSON.stringify(st)); } catch { /* quota: keep going without persistence */ }
}
