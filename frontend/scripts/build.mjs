// Bundle the console (TypeScript + Leaflet + CSS) into dist/ with esbuild; copy index.html, and Swagger UI's files
// (npm package swagger-ui-dist) into dist/swagger/ for the server's /docs page.
// Everything the pages load is local: no CDN, no external URL.
import { build } from "esbuild";
import { copyFileSync, mkdirSync, rmSync, readdirSync, readFileSync, writeFileSync } from "node:fs";
import { join, sep } from "node:path";

// Leaflet's default attribution prefix links to its web site; the console sets its own prefix, and the
// bundle should hold no external address at all, so the link is dropped from Leaflet's source here.
const noExternalLinks = {
  name: "no-external-links",
  setup(b) {
    b.onLoad({ filter: /leaflet[\\/]dist[\\/]leaflet-src\.js$/ }, (args) => ({
      contents: readFileSync(args.path, "utf8").replace(/<a href="https:\/\/leafletjs\.com"[^>]*>/g, "<a>"),
      loader: "js",
    }));
  },
};

/** Fail the build if a shipped file (source maps aside) names any http(s) address but the SVG namespace.
 * `skip`: folders of third-party bundles shipped as published (their addresses are in comments, docs links and
 * defaults that the page using them turns off; tests/app/test_docs_offline.py checks that page). */
function checkOffline(dir, skip = []) {
  const bad = [];
  const skipped = skip.map((s) => join(dir, s));
  for (const entry of readdirSync(dir, { withFileTypes: true, recursive: true })) {
    if (!entry.isFile() || entry.name.endsWith(".map") || entry.name.endsWith(".geojson")) continue;
    const path = join(entry.parentPath ?? entry.path, entry.name);
    if (skipped.some((s) => path.startsWith(s + sep))) continue;
    if (!/\.(js|css|html|svg|json|txt)$/.test(entry.name)) continue;
    const urls = readFileSync(path, "utf8").match(/https?:\/\/[^\s"'`)<>]+/g) ?? [];
    for (const u of urls) if (!u.startsWith("http://www.w3.org/")) bad.push(`${path}: ${u}`);
  }
  if (bad.length) {
    console.error(`build: external addresses in dist/:\n  ${bad.join("\n  ")}`);
    process.exit(1);
  }
}

const out = "dist";
rmSync(join(out, "assets"), { recursive: true, force: true });
rmSync(join(out, "swagger"), { recursive: true, force: true });
mkdirSync(join(out, "licenses"), { recursive: true });

await build({
  entryPoints: { app: "src/main.ts", style: "src/styles/index.css", replay: "src/styles/replay.css" },
  outdir: join(out, "assets"),
  bundle: true,
  minify: true,
  sourcemap: true,
  format: "iife",
  target: ["es2020", "chrome90", "safari15"],
  loader: { ".png": "file", ".svg": "file", ".woff2": "file" },
  assetNames: "[name]-[hash]",
  legalComments: "none",
  logLevel: "info",
  plugins: [noExternalLinks],
});

const version = JSON.parse(readFileSync("package.json", "utf8")).version;
const html = readFileSync("src/index.html", "utf8").replaceAll("__VERSION__", version);
writeFileSync(join(out, "index.html"), html);
copyFileSync("src/favicon.svg", join(out, "favicon.svg"));
copyFileSync("node_modules/leaflet/LICENSE", join(out, "licenses", "leaflet.txt"));

// The server's /docs (Swagger UI) loads these from /docs/assets/ (backend/src/rendezvous/app/server.py).
const swagger = join(out, "swagger");
mkdirSync(swagger, { recursive: true });
for (const f of ["swagger-ui-bundle.js", "swagger-ui.css", "LICENSE", "NOTICE"]) {
  copyFileSync(join("node_modules/swagger-ui-dist", f), join(swagger, f));
}
checkOffline(out, ["swagger"]);
