/** Picking on a replay map, in container pixels. Pure (no Leaflet): the map projects, this compares. */

/** The belief id nearest to a point, within `tol` px, among projected candidates; null when none is that close. */
export function nearestBelief(points: readonly { x: number; y: number; belief: string }[], x: number, y: number,
  tol: number): string | null {
  let best: string | null = null;
  let bestD = tol;
  for (const p of points) {
    const d = Math.hypot(p.x - x, p.y - y);
    if (d <= bestD) { best = p.belief; bestD = d; }
  }
  return best;
}
