// A tiny static file server for the built site (dist/), mounted under a sub-folder (/lab/) to prove
// the relative base works. Used by playwright.config.ts; no dependencies. Every response carries the
// pages' Content-Security-Policy as a header too: a worker's policy comes from its own script's
// response, not from the page's <meta>, so this is what holds the tracer workers to it (and proves
// they need no more than 'wasm-unsafe-eval').
//
// With --cors it serves a lesson pack instead (`npm run lesson:serve -- DIR [PORT]`, and the packs
// e2e spec's second origin): from the root (/), with `Access-Control-Allow-Origin: *` on every
// response, so the app on another origin may read the files (docs/authoring.md).
import { createReadStream, existsSync, readFileSync, statSync } from "node:fs";
import { createServer } from "node:http";
import { extname, join, normalize, resolve } from "node:path";

const argv = process.argv.slice(2);
const cors = argv.includes("--cors");
const positional = argv.filter((a) => !a.startsWith("--"));
const root = resolve(positional[0] ?? (cors ? "." : "dist"));
const port = Number(positional[1] ?? (cors ? 4400 : 4319));
const prefix = cors ? "/" : "/lab/";
const types = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".wasm": "application/wasm",
  ".json": "application/json",
  ".png": "image/png",
  ".svg": "image/svg+xml",
  ".md": "text/markdown; charset=utf-8",
  ".jpg": "image/jpeg",
  ".jpeg": "image/jpeg",
  ".gif": "image/gif",
  ".webp": "image/webp",
};
const corsHeaders = cors ? { "access-control-allow-origin": "*" } : {};

/** The policy in a page's <meta http-equiv="Content-Security-Policy">, or null. */
function metaPolicy(file) {
  const m = /<meta http-equiv="Content-Security-Policy" content="([^"]*)"/.exec(readFileSync(file, "utf8"));
  return m ? m[1] : null;
}
const index = join(root, "index.html");
const sitePolicy = existsSync(index) ? metaPolicy(index) : null;

createServer((req, res) => {
  const url = new URL(req.url ?? "/", "http://localhost");
  if (!cors && (url.pathname === "/" || url.pathname === "/lab")) {
    res.writeHead(302, { location: prefix });
    res.end();
    return;
  }
  if (!url.pathname.startsWith(prefix)) {
    res.writeHead(404, corsHeaders).end("not found");
    return;
  }
  let rel = decodeURIComponent(url.pathname.slice(prefix.length)) || "index.html";
  if (rel.endsWith("/")) rel += "index.html";
  const file = normalize(join(root, rel));
  if (!file.startsWith(root) || !existsSync(file) || !statSync(file).isFile()) {
    res.writeHead(404, corsHeaders).end("not found");
    return;
  }
  const policy = extname(file) === ".html" ? metaPolicy(file) : sitePolicy;
  res.writeHead(200, {
    "content-type": types[extname(file)] ?? "application/octet-stream",
    "cache-control": "no-store",
    ...corsHeaders,
    ...(policy ? { "content-security-policy": policy } : {}),
  });
  createReadStream(file).pipe(res);
}).listen(port, "127.0.0.1", () => {
  console.log(`serving ${root} at http://127.0.0.1:${port}${prefix}`);
  if (cors)
    console.log(
      `a lesson pack: open the app with ?lessons=http://127.0.0.1:${port}/ (e.g. http://127.0.0.1:5173/?lessons=http://127.0.0.1:${port}/ under npm start)`,
    );
});
