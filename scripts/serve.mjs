// Static server for the demo page: serves www/ at / and the built package at /pkg/.
// Loopback only; sends a Content-Security-Policy that forbids any outgoing connection.
import { createServer } from "node:http";
import { readFile, stat } from "node:fs/promises";
import { extname, join, normalize, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const root = resolve(fileURLToPath(new URL("..", import.meta.url)));
const args = process.argv.slice(2);
const portArg = args.indexOf("--port");
const port = portArg >= 0 ? Number(args[portArg + 1]) : 8080;

const types = {
  ".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
  ".mjs": "text/javascript; charset=utf-8", ".css": "text/css; charset=utf-8",
  ".json": "application/json", ".wasm": "application/wasm", ".csv": "text/csv; charset=utf-8",
  ".svg": "image/svg+xml", ".png": "image/png", ".ts": "text/plain; charset=utf-8",
};
export const CSP = "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self'; " +
  "connect-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; " +
  "object-src 'none'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

function resolvePath(url) {
  const p = decodeURIComponent(new URL(url, "http://localhost").pathname);
  const [base, rest] = p.startsWith("/pkg/") ? ["pkg", p.slice(5)]
    : p.startsWith("/node_modules/") ? ["node_modules", p.slice(14)] : ["www", p.slice(1)];
  const file = normalize(join(root, base, rest || "index.html"));
  if (!file.startsWith(join(root, base))) return null;
  return file;
}

/** Starts the server on 127.0.0.1:`port` (0: any free port); resolves to the http.Server. */
export function serve(port) {
  const server = createServer(async (req, res) => {
  try {
    let file = resolvePath(req.url);
    if (!file) { res.writeHead(403).end(); return; }
    if ((await stat(file)).isDirectory()) file = join(file, "index.html");
    const body = await readFile(file);
    res.writeHead(200, {
      "content-type": types[extname(file)] ?? "application/octet-stream",
      "content-security-policy": CSP, "cache-control": "no-store",
      "x-content-type-options": "nosniff",
    });
    res.end(body);
  } catch {
    res.writeHead(404, { "content-type": "text/plain" }).end("not found");
  }
});
  return new Promise((ok) => server.listen(port, "127.0.0.1", () => ok(server)));
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const server = await serve(port);
  console.log(`ecodrive demo: http://127.0.0.1:${server.address().port}/ (Ctrl-C to stop)`);
}
