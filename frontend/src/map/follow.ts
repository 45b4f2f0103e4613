/** Following the boat on the map (pure: container pixels in, a yes or no out). */

/** Whether a point has left the inner box of a `w` x `h` view, `margin` (a fraction of each side) in from its edges:
 * the view then pans to bring the boat back to the centre. Jumps every few minutes, not a map that crawls under the
 * operator's finger. */
export function leftInner(x: number, y: number, w: number, h: number, margin = 0.2): boolean {
  return x < w * margin || x > w * (1 - margin) || y < h * margin || y > h * (1 - margin);
}
