/**
 * Range rings around the boat at a 1-2-5 step chosen from the zoom (rings ~`targetPx` apart),
 * labelled on their north side. Nothing is drawn before the first boat fix.
 */
import L from "leaflet";
import { destination, formatDistance, niceStep } from "../../geo/geodesy";
import type { MapLayer, RenderContext, Renderers } from "../layer";

export class RangeRingsLayer implements MapLayer {
  readonly id = "rings";
  readonly label = "Range rings";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private key = "";
  private rings = 0;

  constructor(private readonly renderers: Renderers, private readonly ringCount = 4, private readonly targetPx = 90) {}

  update(ctx: RenderContext): void {
    const boat = ctx.state.boat;
    const zoom = ctx.map.getZoom();
    const key = boat
      ? `${boat.lat.toFixed(5)},${boat.lon.toFixed(5)},${zoom},${ctx.stale.boat},${ctx.palette.version},${ctx.refLon}` : "";
    if (key === this.key) return;
    this.key = key;
    this.layer.clearLayers();
    this.rings = 0;
    if (!boat) return;
    const metresPerPx = 40_075_016.7 * Math.cos((boat.lat * Math.PI) / 180) / (256 * 2 ** zoom);
    const step = niceStep(metresPerPx * this.targetPx);
    const opacity = ctx.stale.boat ? 0.35 : 0.8;
    for (let i = 1; i <= this.ringCount; i++) {
      const r = step * i;
      L.circle(ctx.ll(boat.lat, boat.lon), { radius: r, renderer: this.renderers.grid, interactive: false, fill: false,
        color: ctx.palette.rings, weight: 1.2, opacity }).addTo(this.layer);
      L.marker(ctx.ll(...destination(boat.lat, boat.lon, 0, r)), {
        interactive: false, keyboard: false,
        icon: L.divIcon({ className: "ring-label", html: `<span>${formatDistance(r)}</span>`, iconSize: undefined }),
      }).addTo(this.layer);
      this.rings++;
    }
  }

  count(): number {
    return this.rings;
  }
}
