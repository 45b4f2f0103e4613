// Natural Earth 50m land (npm world-atlas, TopoJSON) -> dist/basemap/land50m.geojson, at build time.
// Rounds coordinates (config land_decimals) and keeps only polygons within the regional window
// (the coast bbox grown by land_margin_deg); land_margin_deg <= 0 keeps the whole world.
import { readFileSync, writeFileSync, mkdirSync, statSync } from "node:fs";
import { createRequire } from "node:module";
import { join } from "node:path";
import { parseArgs } from "node:util";
import { feature } from "topojson-client";

const require = createRequire(import.meta.url);

function fail(msg) {
  console.error(`build_land: ${msg}`);
  process.exit(2);
}

function loadConfig(path) {
  try {
    return JSON.parse(readFileSync(path, "utf8"));
  } catch (err) {
    return fail(`cannot read config ${path}: ${err.message}`);
  }
}

function roundRing(ring, factor) {
  const out = [];
  for (const [lon, lat] of ring) {
    const p = [Math.round(lon * factor) / factor, Math.round(lat * factor) / factor];
    const last = out[out.length - 1];
    if (!last || last[0] !== p[0] || last[1] !== p[1]) out.push(p);
  }
  return out;
}

function ringBox(ring) {
  let w = Infinity, s = Infinity, e = -Infinity, n = -Infinity;
  for (const [lon, lat] of ring) {
    w = Math.min(w, lon); e = Math.max(e, lon); s = Math.min(s, lat); n = Math.max(n, lat);
  }
  return { w, s, e, n };
}

// The window's longitude spans: one, or two when it crosses 180 deg (its west east of its east, RFC 7946, or grown
// past +-180 by the margin).
function lonSpans(win) {
  if (win.east - win.west >= 360) return [[-180, 180]];
  const w = ((win.west + 540) % 360) - 180, e = ((win.east + 540) % 360) - 180;
  return w <= e ? [[w, e]] : [[w, 180], [-180, e]];
}

function overlaps(a, win, spans) {
  if (a.n < win.south || a.s > win.north) return false;
  return spans.some(([w, e]) => !(a.e < w || a.w > e));
}

function main() {
  const { values } = parseArgs({ options: { config: { type: "string" }, out: { type: "string" } } });
  if (!values.out) fail("--out DIR is required");
  const cfg = values.config ? loadConfig(values.config) : {};
  const decimals = Number(cfg.land_decimals ?? 3);
  const margin = Number(cfg.land_margin_deg ?? 0);
  const b = cfg.bbox ?? { west: -180, south: -90, east: 180, north: 90 };
  const east = b.east < b.west ? b.east + 360 : b.east; // a bbox across 180 deg
  const win = margin > 0
    ? { west: b.west - margin, south: b.south - margin, east: east + margin, north: b.north + margin }
    : { west: -180, south: -90, east: 180, north: 90 };
  const spans = lonSpans(win);
  const topo = JSON.parse(readFileSync(require.resolve("world-atlas/land-50m.json"), "utf8"));
  const land = feature(topo, topo.objects.land);
  const factor = 10 ** decimals;
  const polygons = [];
  let vertices = 0;
  for (const f of land.features) {
    const polys = f.geometry.type === "MultiPolygon" ? f.geometry.coordinates : [f.geometry.coordinates];
    for (const poly of polys) {
      if (!overlaps(ringBox(poly[0]), win, spans)) continue;
      const rings = poly.map((r) => roundRing(r, factor)).filter((r) => r.length >= 4);
      if (rings.length === 0) continue;
      vertices += rings.reduce((acc, r) => acc + r.length - 1, 0);
      polygons.push(rings);
    }
  }
  const out = {
    type: "FeatureCollection",
    features: [{ type: "Feature", properties: { source: "Natural Earth 50m land (world-atlas)" },
      geometry: { type: "MultiPolygon", coordinates: polygons } }],
  };
  mkdirSync(values.out, { recursive: true });
  const file = join(values.out, "land50m.geojson");
  writeFileSync(file, JSON.stringify(out));
  const manifest = { window: win, polygons: polygons.length, vertices, decimals, bytes: statSync(file).size,
    licence: "Natural Earth (public domain), via world-atlas" };
  writeFileSync(join(values.out, "land50m.manifest.json"), JSON.stringify(manifest, null, 1));
  console.log(`build_land: ${polygons.length} polygons, ${vertices} vertices -> ${file}`);
}

main();
