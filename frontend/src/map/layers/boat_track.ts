/** The boat's track (last 2 h, as the snapshot and boat_fix events give it), faded when the fix is stale. */
import L from "leaflet";
import type { MapLayer, RenderContext, Renderers } from "../layer";
import { lonSpan } from "../lon_frame";
import type { TrackPoint } from "../../state/types";

export class BoatTrackLayer implements MapLayer {
  readonly id = "track";
  readonly label = "Boat track";
  readonly defaultOn = true;
  readonly layer: L.Polyline;
  private drawn: TrackPoint[] | null = null;
  private refLon = NaN;
  private styleKey = "";
  private spanDeg = 0;

  constructor(renderers: Renderers) {
    this.layer = L.polyline([], { renderer: renderers.data, interactive: false, weight: 3, lineJoin: "round" });
  }

  update(ctx: RenderContext): void {
    const track = ctx.state.boatTrack;
    if (track !== this.drawn || ctx.refLon !== this.refLon) {
      this.drawn = track;
      this.refLon = ctx.refLon;
      const pts = track.map(([, lon, lat]) => ctx.ll(lat, lon));
      this.layer.setLatLngs(pts);
      this.spanDeg = lonSpan(pts.map((p) => p[1]));
    }
    const styleKey = `${ctx.stale.boat}|${ctx.palette.version}`;
    if (styleKey !== this.styleKey) {
      this.styleKey = styleKey;
      this.layer.setStyle({ color: ctx.palette.track, opacity: ctx.stale.boat ? 0.35 : 0.85,
        dashArray: ctx.stale.boat ? "6 6" : undefined });
    }
  }

  count(): number {
    return this.drawn?.length ?? 0;
  }

  /** data-lon-span: degrees of longitude the drawn track covers on the map (a track across 180 deg stays small) */
  attrs(): Record<string, string> {
    return { "data-lon-span": this.spanDeg.toFixed(6) };
  }
}
