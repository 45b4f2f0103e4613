/**
 * The UAV operating area the check point enforces (state/operating_area.ts): the circle and/or the polygon as a
 * thick dashed outline (no fill: the map underneath stays readable). A circle is labelled at its edge nearest the
 * boat, with the boat's distance to it (the limit that matters first), the text running inwards from an east or
 * west edge; a polygon at its northernmost vertex.
 * Colour: CSS --map-area (theme.css, high contrast too).
 */
import L from "leaflet";
import { destination, distanceM, formatDistance } from "../../geo/geodesy";
import { initialBearing } from "../../state/cluster_fans";
import { areaKey, insideArea } from "../../state/operating_area";
import type { OperatingArea } from "../../state/types";
import type { MapLayer, RenderContext, Renderers } from "../layer";

function areaColour(): string {
  if (typeof document === "undefined") return "#b35c00";
  return getComputedStyle(document.body).getPropertyValue("--map-area").trim() || "#b35c00";
}

export class OperatingAreaLayer implements MapLayer {
  readonly id = "area";
  readonly label = "Operating area (UAV)";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private key = "-";
  private area: OperatingArea | null = null;
  private boatInside: boolean | null = null;

  constructor(private readonly renderers: Renderers) {}

  update(ctx: RenderContext): void {
    const area = ctx.state.area;
    const boat = ctx.state.boat;
    this.boatInside = area === null || boat === null ? null : insideArea(area, boat.lat, boat.lon);
    // the label follows the boat in ~100 m steps
    const boatKey = boat === null ? "" : `${boat.lat.toFixed(3)},${boat.lon.toFixed(3)}`;
    const key = `${areaKey(area)}|${ctx.palette.version}|${boatKey}|${ctx.refLon}`;
    if (key === this.key) return;
    this.key = key;
    this.area = area;
    this.layer.clearLayers();
    if (area === null) return;
    const color = areaColour();
    const style: L.PolylineOptions = { renderer: this.renderers.grid, interactive: false, color, weight: 3,
      opacity: 0.9, dashArray: "14 6 3 6", fill: false };
    let at: [number, number] | null = null;
    let side: "west" | "east" | "" = "";
    let text = "UAV operating area";
    if (area.circle) {
      const c = area.circle;
      L.circle(ctx.ll(c.lat, c.lon), { ...style, radius: c.radius_m }).addTo(this.layer);
      const d = boat === null ? 0 : distanceM(c.lat, c.lon, boat.lat, boat.lon);
      const towards = boat === null || d < 1 ? 0 : initialBearing(c.lat, c.lon, boat.lat, boat.lon);
      at = destination(c.lat, c.lon, towards, c.radius_m);
      // the text runs from the edge into the circle, not half outside it (where the map's edge often cuts it)
      side = towards > 200 && towards < 340 ? "west" : towards > 20 && towards < 160 ? "east" : "";
      text += boat === null ? ` (r ${formatDistance(c.radius_m)})`
        : ` · edge ${formatDistance(Math.max(0, c.radius_m - d))} from the boat`;
    }
    if (area.polygon.length >= 3) {
      L.polygon(area.polygon.map((p) => ctx.ll(p[0], p[1])), style).addTo(this.layer);
      at ??= area.polygon.reduce((a, b) => (b[0] > a[0] ? b : a));
    }
    if (at !== null) {
      L.marker(ctx.ll(...at), { interactive: false, keyboard: false, icon: L.divIcon({ className: "area-label",
        iconSize: undefined, html: `<span data-testid="area-label" class="${side ? `on-${side}` : ""}">${text}</span>` }) })
        .addTo(this.layer);
    }
  }

  count(): number {
    if (this.area === null) return 0;
    return (this.area.circle ? 1 : 0) + (this.area.polygon.length >= 3 ? 1 : 0);
  }

  attrs(): Record<string, string> {
    return { "data-radius-m": this.area?.circle ? String(Math.round(this.area.circle.radius_m)) : "",
      "data-vertices": String(this.area?.polygon.length ?? 0),
      "data-boat-inside": this.boatInside === null ? "" : String(this.boatInside) };
  }
}
