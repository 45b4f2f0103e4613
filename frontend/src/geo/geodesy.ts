/** Spherical-earth helpers for drawing (metre-level accuracy over a few km is plenty for display). */

export const EARTH_RADIUS_M = 6_371_008.8;
const D2R = Math.PI / 180;

/** Point `distM` metres from (lat, lon) along compass bearing `bearingDeg`: [lat, lon] degrees. */
export function destination(lat: number, lon: number, bearingDeg: number, distM: number): [number, number] {
  const d = distM / EARTH_RADIUS_M;
  const th = bearingDeg * D2R;
  const p1 = lat * D2R;
  const l1 = lon * D2R;
  const p2 = Math.asin(Math.sin(p1) * Math.cos(d) + Math.cos(p1) * Math.sin(d) * Math.cos(th));
  const l2 = l1 + Math.atan2(Math.sin(th) * Math.sin(d) * Math.cos(p1), Math.cos(d) - Math.sin(p1) * Math.sin(p2));
  return [p2 / D2R, ((l2 / D2R + 540) % 360) - 180];
}

/** `lon` wrapped into [-180, 180) degrees. */
export function wrapLon(lon: number): number {
  return lon - 360 * Math.floor((lon + 180) / 360);
}

/** The copy lon + 360 k in [ref - 180, ref + 180): the one nearest the longitude `ref` (degrees, any real). */
export function nearLon(lon: number, ref: number): number {
  return ref + wrapLon(lon - ref);
}

/** Great-circle distance in metres. */
export function distanceM(lat1: number, lon1: number, lat2: number, lon2: number): number {
  const dp = (lat2 - lat1) * D2R;
  const dl = (lon2 - lon1) * D2R;
  const a = Math.sin(dp / 2) ** 2 + Math.cos(lat1 * D2R) * Math.cos(lat2 * D2R) * Math.sin(dl / 2) ** 2;
  return 2 * EARTH_RADIUS_M * Math.asin(Math.min(1, Math.sqrt(a)));
}

/** Wedge polygon from an origin along `bearingDeg` +- `halfWidthDeg`, `lengthM` long: [lat, lon] ring. */
export function wedge(lat: number, lon: number, bearingDeg: number, halfWidthDeg: number, lengthM: number,
  steps = 4): [number, number][] {
  const ring: [number, number][] = [[lat, lon]];
  for (let i = 0; i <= steps; i++) {
    const b = bearingDeg - halfWidthDeg + (2 * halfWidthDeg * i) / steps;
    ring.push(destination(lat, lon, b, lengthM));
  }
  return ring;
}

/** The "nice" step (1-2-5 series) nearest above `raw`. */
export function niceStep(raw: number, series: readonly number[] = [1, 2, 5]): number {
  const mag = 10 ** Math.floor(Math.log10(raw));
  for (const s of series) if (s * mag >= raw) return s * mag;
  return 10 * mag;
}

/** Degrees as a compact degrees-minutes label: 15°30'N, 61°24.5'W. */
export function formatDm(value: number, axis: "lat" | "lon"): string {
  const hemi = axis === "lat" ? (value >= 0 ? "N" : "S") : (value >= 0 ? "E" : "W");
  const a = Math.abs(value);
  let deg = Math.floor(a + 1e-9);
  let min = (a - deg) * 60;
  if (min > 59.995) { deg += 1; min = 0; }
  const m = Math.abs(min - Math.round(min)) < 0.005 ? String(Math.round(min)) : min.toFixed(1);
  return min < 0.005 ? `${deg}°${hemi}` : `${deg}°${m}'${hemi}`;
}

/** A distance label: 500 m, 1 km, 2.5 km. */
export function formatDistance(m: number): string {
  return m < 1000 ? `${Math.round(m)} m` : `${+(m / 1000).toFixed(1)} km`;
}
