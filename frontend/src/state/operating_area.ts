/**
 * The UAV operating area as the check point enforces it (server [safety] settings, published in the snapshot's
 * `safety`): a circle (area_centre_lat/lon + area_radius_m, metres) and/or a polygon (area_polygon [[lat, lon]...],
 * >= 3 vertices). Either may be set; a target must lie inside both (core/safety.py inside_area).
 */
import { distanceM, nearLon } from "../geo/geodesy";
import { isObj, num } from "./parse";
import type { OperatingArea } from "./types";

/** The area from a snapshot's `safety` object; null when neither a circle nor a polygon is configured. */
export function parseArea(safety: unknown): OperatingArea | null {
  if (!isObj(safety)) return null;
  const lat = num(safety.area_centre_lat), lon = num(safety.area_centre_lon), r = num(safety.area_radius_m);
  const circle = lat !== null && lon !== null && r !== null && r > 0 ? { lat, lon, radius_m: r } : null;
  const polygon: [number, number][] = [];
  if (Array.isArray(safety.area_polygon)) {
    for (const p of safety.area_polygon) {
      if (!Array.isArray(p)) continue;
      const a = num(p[0]), o = num(p[1]);
      if (a !== null && o !== null && Math.abs(a) <= 90 && Math.abs(o) <= 180) polygon.push([a, o]);
    }
  }
  const poly = polygon.length >= 3 ? polygon : [];
  return circle === null && poly.length === 0 ? null : { circle, polygon: poly };
}

/**
 * Ray casting in degrees (fine for an area a few km across): is (lat, lon) inside the ring? Each vertex's longitude
 * is taken at its copy nearest the point's, so an area across 180 deg works too.
 */
export function insidePolygon(lat: number, lon: number, ring: readonly [number, number][]): boolean {
  let inside = false;
  for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
    const ai = ring[i][0], oi = nearLon(ring[i][1], lon), aj = ring[j][0], oj = nearLon(ring[j][1], lon);
    if ((ai > lat) !== (aj > lat) && lon < ((oj - oi) * (lat - ai)) / (aj - ai) + oi) inside = !inside;
  }
  return inside;
}

/** Is a point inside the area (every configured part of it)? */
export function insideArea(area: OperatingArea, lat: number, lon: number): boolean {
  if (area.circle && distanceM(lat, lon, area.circle.lat, area.circle.lon) > area.circle.radius_m) return false;
  return area.polygon.length < 3 || insidePolygon(lat, lon, area.polygon);
}

/** A stable key of the area (to redraw only when it changes). */
export function areaKey(area: OperatingArea | null): string {
  if (area === null) return "";
  const c = area.circle;
  return `${c ? `${c.lat},${c.lon},${c.radius_m}` : "-"}|${area.polygon.map((p) => p.join(",")).join(";")}`;
}
