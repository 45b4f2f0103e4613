/** Tap hit-testing in container pixels. Pure (no Leaflet): the map projects, this compares. */

/**
 * The index of the item whose centre is nearest to (x, y) among those whose reach (px from the centre) covers it;
 * null when none does. Leaflet's canvas gives a tap to the topmost shape under it, so of two overlapping reaches the
 * one drawn last won even for a tap on the other's centre.
 */
export function nearestHit(items: readonly { x: number; y: number; reach: number }[], x: number, y: number): number | null {
  let best: number | null = null;
  let bestD = Infinity;
  items.forEach((p, i) => {
    const d = Math.hypot(p.x - x, p.y - y);
    if (d <= p.reach && d < bestD) { best = i; bestD = d; }
  });
  return best;
}
