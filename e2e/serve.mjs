// A tiny static file server for the built site (dist/), mounted under a sub-folder (/lab/) to prove
// the relative base works. Used by playwright.config.ts; no dependencies. Every response carries the
// pages' Content-Security-Policy as a header too: a worker's policy comes from its own script's
// response, not from the page's <meta>, so this is what holds the tracer workers to it (and proves
// they need no more than 'wasm-unsafe-eval').
import { createReadStream, existsSync, readFileSync, statSync } from "node:fs";
import { createServer } from "node:http";
import { extname, join, normalize, resolve } from "node:path";

const root = resolve(process.argv[2] ?? "dist");
const port = Number(process.argv[3] ?? 4319);
const prefix = "/lab/";
const types = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".wasm": "application/wasm",
  ".json": "application/json",
  ".png": "image/png",
  ".svg": "image/svg+xml",
};

/** The policy in a page's <meta http-equiv="Content-Security-Policy">, or null. */
function metaPolicy(file) {
  const m = /<meta http-equiv="Content-Security-Policy" content="([^"]*)"/.exec(readFileSync(file, "utf8"));
  return m ? m[1] : null;
}
const index = join(root, "index.html");
const sitePolicy = existsSync(index) ? metaPolicy(index) : null;

createServer((req, res) => {
  const url = new URL(req.url ?? "/", "http://localhost");
  if (url.pathname === "/" || url.pathname === "/lab") {
    res.writeHead(302, { location: prefix });
    res.end();
    return;
  }
  if (!url.pathname.startsWith(prefix)) {
    res.writeHead(404).end("not found");
    return;
  }
  let rel = decodeURIComponent(url.pathname.slice(prefix.length)) || "index.html";
  if (rel.endsWith("/")) rel += "index.html";
  const file = normalize(join(root, rel));
  if (!file.startsWith(root) || !existsSync(file) || !statSync(file).isFile()) {
    res.writeHead(404).end("not found");
    return;
  }
  const policy = extname(file) === ".html" ? metaPolicy(file) : sitePolicy;
  res.writeHead(200, {
    "content-type": types[extname(file)] ?? "application/octet-stream",
    "cache-control": "no-store",
    ...(policy ? { "content-security-policy": policy } : {}),
  });
  createReadStream(file).pipe(res);
}).listen(port, "127.0.0.1", () => {
  console.log(`serving ${root} at http://127.0.0.1:${port}${prefix}`);
});
