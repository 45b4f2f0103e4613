/**
 * The UAV's reachable radius around the boat for its remaining flight time: (remaining - reserve) / 2 x cruise
 * speed (state/uav.ts reachRadiusM), dashed and labelled as an estimate. Nothing without a boat fix and a
 * remaining flight time.
 */
import L from "leaflet";
import { destination, formatDistance } from "../../geo/geodesy";
import { reachRadiusM, reserveS, uavView } from "../../state/uav";
import type { MapLayer, RenderContext, Renderers } from "../layer";

export class ReachLayer implements MapLayer {
  readonly id = "reach";
  readonly label = "UAV reach (estimate)";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private key = "";
  private radius: number | null = null;

  constructor(private readonly renderers: Renderers) {}

  update(ctx: RenderContext): void {
    const boat = ctx.state.boat;
    const v = uavView(ctx.state.uav);
    const r = boat === null || v === null ? null : reachRadiusM(v.remaining_flight_s, reserveS(ctx.state));
    const key = r === null || boat === null ? ""
      : `${boat.lat.toFixed(4)},${boat.lon.toFixed(4)},${Math.round(r / 25)},${ctx.palette.version},${ctx.refLon}`;
    if (key === this.key) return;
    this.key = key;
    this.radius = r;
    this.layer.clearLayers();
    if (r === null || boat === null) return;
    L.circle(ctx.ll(boat.lat, boat.lon), { radius: r, renderer: this.renderers.grid, interactive: false, fill: false,
      color: ctx.palette.reach, weight: 2.5, opacity: 0.9, dashArray: "10 8" }).addTo(this.layer);
    L.marker(ctx.ll(...destination(boat.lat, boat.lon, 180, r)), { interactive: false, keyboard: false,
      icon: L.divIcon({ className: "reach-label", iconSize: undefined,
        html: `<span data-testid="reach-label">UAV reach ≈ ${formatDistance(r)} (estimate)</span>` }) }).addTo(this.layer);
  }

  count(): number {
    return this.radius === null ? 0 : 1;
  }

  attrs(): Record<string, string> {
    return { "data-radius-m": this.radius === null ? "" : String(Math.round(this.radius)) };
  }
}
