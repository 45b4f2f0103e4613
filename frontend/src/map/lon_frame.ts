/**
 * Longitudes on the map's plane. Leaflet draws a longitude where its number says, so a track from 179.99 E to
 * 179.99 W would cross the whole world and a boat there would see half its data off screen. The map keeps a
 * reference longitude (its view's centre, re-anchored only when the view moves more than `ANCHOR_DEG` from it) and
 * draws every position at the copy, lon + 360 k, nearest to it. Positions are WGS84 degrees; a "frame" longitude is
 * one on Leaflet's plane (any real number), a wrapped one is in [-180, 180).
 *
 * Base-map polygons are moved whole (one k per polygon), never vertex by vertex, so a coast on the far side of
 * the world is never torn across the map; a ring that crosses 180 deg is first made continuous.
 */
import type { FeatureCollection, Geometry, Position } from "geojson";
import { nearLon } from "../geo/geodesy";

/** How far (degrees) the view's centre may move from the reference before the reference follows it. */
export const ANCHOR_DEG = 90;

/** The reference for a view centred at frame longitude `centre`: `ref` kept while within ANCHOR_DEG, else `centre`. */
export function anchorRef(ref: number, centre: number): number {
  return Math.abs(centre - ref) > ANCHOR_DEG ? centre : ref;
}

/**
 * A GeoJSON ring ([lon, lat] positions) made continuous: each longitude is the copy nearest the one before it, the
 * first the copy nearest `start` when given. Returns null for a ring around a pole (Antarctica's), whose continuous
 * longitudes end 360 deg from where they start: such a ring is only closed in its wrapped form, so it is kept as it is.
 */
export function continuousRing(ring: Position[], start: number | null = null): Position[] | null {
  const out: Position[] = [];
  let prev: number | null = start;
  for (const p of ring) {
    const lon: number = prev === null ? p[0] : nearLon(p[0], prev);
    out.push([lon, ...p.slice(1)]);
    prev = lon;
  }
  if (out.length > 1 && Math.abs(out[out.length - 1][0] - out[0][0] - (ring[ring.length - 1][0] - ring[0][0])) > 180) {
    return null;
  }
  return out;
}

/**
 * A polygon's rings made continuous (its holes next to its outer ring) and moved by one 360 k so that its outer
 * ring's middle is nearest `ref`.
 */
export function placePolygon(rings: Position[][], ref: number): Position[][] {
  if (rings.length === 0) return rings;
  const outer = continuousRing(rings[0]);
  if (outer === null || outer.length === 0) return rings;
  const cont = [outer, ...rings.slice(1).map((r) => continuousRing(r, outer[0][0]))];
  if (cont.some((r) => r === null)) return rings;
  let w = Infinity, e = -Infinity;
  for (const p of outer) { w = Math.min(w, p[0]); e = Math.max(e, p[0]); }
  if (!Number.isFinite(w)) return rings;
  const mid = (w + e) / 2;
  const shift = nearLon(mid, ref) - mid;
  return (cont as Position[][]).map((r) => r.map((p) => [p[0] + shift, ...p.slice(1)]));
}

/** A GeoJSON geometry with every polygon placed near `ref` (placePolygon); other geometry types unchanged. */
export function placeGeometry(g: Geometry, ref: number): Geometry {
  switch (g.type) {
    case "Polygon":
      return { ...g, coordinates: placePolygon(g.coordinates, ref) };
    case "MultiPolygon":
      return { ...g, coordinates: g.coordinates.map((poly) => placePolygon(poly, ref)) };
    case "GeometryCollection":
      return { ...g, geometries: g.geometries.map((x) => placeGeometry(x, ref)) };
    default:
      return g;
  }
}

/** Every feature's geometry placed near `ref` (placeGeometry); properties kept. */
export function placeFeatures(fc: FeatureCollection, ref: number): FeatureCollection {
  const features = fc.features.map((f) => (f.geometry ? { ...f, geometry: placeGeometry(f.geometry, ref) } : f));
  return { ...fc, features };
}

/** East-west extent (degrees) of longitudes as drawn; 0 for none. */
export function lonSpan(lons: readonly number[]): number {
  return lons.length === 0 ? 0 : Math.max(...lons) - Math.min(...lons);
}

/**
 * Polygons with an edge more than 180 deg of longitude long as drawn, i.e. torn across the world and drawn as a band
 * over the whole map. Only a ring around a pole should have one (Antarctica's closing edge along its cut).
 */
export function tornPolygons(fc: FeatureCollection | null): number {
  let n = 0;
  const torn = (ring: Position[]): boolean => ring.some((p, i) => i > 0 && Math.abs(p[0] - ring[i - 1][0]) > 180);
  const count = (g: Geometry): void => {
    if (g.type === "GeometryCollection") { g.geometries.forEach(count); return; }
    const polys = g.type === "Polygon" ? [g.coordinates] : g.type === "MultiPolygon" ? g.coordinates : [];
    for (const p of polys) if (p.some(torn)) n++;
  };
  for (const f of fc?.features ?? []) if (f.geometry) count(f.geometry);
  return n;
}
