/** Picking on a replay map, in container pixels. Pure (no Leaflet): the map projects, this compares. */
import { nearestHit } from "../map/hit";

/** The belief id nearest to a point, within `tol` px, among projected candidates; null when none is that close. */
export function nearestBelief(points: readonly { x: number; y: number; belief: string }[], x: number, y: number,
  tol: number): string | null {
  const i = nearestHit(points.map((p) => ({ x: p.x, y: p.y, reach: tol })), x, y);
  return i === null ? null : points[i].belief;
}
