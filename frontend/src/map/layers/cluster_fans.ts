/**
 * AOA cluster fans: the estimator's clusters of the latest batch (state/cluster_fans.ts), one wedge of +- std per
 * mirror bearing from the array, in the colour of the belief each matched (grey when unmatched). A resolved
 * belief's side is solid, its mirror ghost dashed and faint; unresolved pairs are drawn alike. Fans fade with age;
 * stale ones are hollow, dotted and labelled with their age. Distinct from `fans` (every raw detection).
 */
import L from "leaflet";
import { destination, wedge } from "../../geo/geodesy";
import { clusterFans, type ClusterFan } from "../../state/cluster_fans";
import type { BeliefSnapshot } from "../../state/types";
import { escapeHtml, formatAge } from "../../ui/dom";
import type { MapLayer, RenderContext, Renderers } from "../layer";

export class ClusterFansLayer implements MapLayer {
  readonly id = "clusters";
  readonly label = "Cluster fans (groups)";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private drawn: BeliefSnapshot | null = null;
  private key = "";
  private fans: ClusterFan[] = [];
  private paths: L.Path[] = [];
  private aboveSeq = -1;

  constructor(private readonly renderers: Renderers) {}

  update(ctx: RenderContext): void {
    const snap = ctx.state.beliefs;
    const fans = clusterFans(snap, ctx.now);
    // Redraw on a new snapshot, a theme change, a fading step or a stale flip (not on every 1 s tick).
    const key = `${ctx.palette.version}|${ctx.refLon}|${fans.map((f) => `${Math.round(f.opacity * 10)}${f.stale ? "s" : ""}${
      f.stale ? Math.floor(f.ageS / 60) : ""}`).join(",")}`;
    const batches = ctx.state.acoustic;
    const newestSeq = batches.length ? batches[batches.length - 1].seq : -1;
    if (snap === this.drawn && key === this.key) {
      // new raw bearing fans are drawn after ours on the shared canvas: keep the groups' fans on top
      if (newestSeq !== this.aboveSeq) for (const p of this.paths) p.bringToFront();
      this.aboveSeq = newestSeq;
      return;
    }
    this.drawn = snap;
    this.key = key;
    this.fans = fans;
    this.aboveSeq = newestSeq;
    this.layer.clearLayers();
    this.paths = [];
    for (const f of fans) this.draw(f, ctx);
  }

  private draw(f: ClusterFan, ctx: RenderContext): void {
    const color = f.status === null ? ctx.palette.status.unknown : ctx.palette.status[f.status] ?? ctx.palette.status.unknown;
    const ghost = f.role === "ghost";
    const style: L.PolylineOptions = {
      renderer: this.renderers.data, interactive: false, color, opacity: f.opacity,
      weight: ghost ? 1.5 : f.role === "real" ? 3 : 2.5,
      dashArray: f.stale ? "2 7" : ghost ? "7 6" : undefined,
      fillColor: color, fillOpacity: f.stale ? 0 : (ghost ? 0.04 : f.role === "real" ? 0.28 : 0.18) * f.opacity,
    };
    const [lat, lon] = f.origin;
    this.paths.push(L.polygon(wedge(lat, lon, f.bearing, f.halfWidthDeg, f.lengthM, 6).map((p) => ctx.ll(...p)), style)
      .addTo(this.layer));
    // Centre line: the bearing itself, so a narrow wedge still reads at low zoom; a light casing sets a group's fan
    // apart from the raw bearing fans underneath.
    const tip = ctx.ll(...destination(lat, lon, f.bearing, f.lengthM));
    const line: L.LatLngTuple[] = [ctx.ll(lat, lon), tip];
    if (!ghost && !f.stale) {
      this.paths.push(L.polyline(line, { renderer: this.renderers.data, interactive: false, color: ctx.palette.sea,
        weight: 5, opacity: 0.8 * f.opacity }).addTo(this.layer));
    }
    this.paths.push(L.polyline(line, { ...style, weight: ghost ? 1 : 2, fill: false }).addTo(this.layer));
    const name = f.belief ?? "unmatched";
    const text = `${name}${ghost ? " (mirror)" : ""}${f.stale ? ` · ${formatAge(f.ageS)} old` : ""}`;
    L.marker(tip, { interactive: false, keyboard: false,
      icon: L.divIcon({ className: "cluster-label", iconSize: undefined,
        html: `<span data-testid="cluster-label" data-belief="${escapeHtml(f.belief ?? "")}" data-role="${f.role}"`
          + ` data-stale="${f.stale}" class="is-${f.role}${f.stale ? " is-stale" : ""}" style="border-color:${
            escapeHtml(color)}">${escapeHtml(text)}</span>` }) }).addTo(this.layer);
  }

  /** clusters drawn (each as two fans) */
  count(): number {
    return this.fans.length / 2;
  }

  attrs(): Record<string, string> {
    const n = (role: string) => String(this.fans.filter((f) => f.role === role).length);
    const ages = this.fans.map((f) => f.ageS);
    return { "data-fans": String(this.fans.length), "data-real": n("real"), "data-ghost": n("ghost"),
      "data-pair": n("pair"), "data-matched": String(new Set(this.fans.filter((f) => f.belief).map((f) => f.cluster)).size),
      "data-stale": String(this.fans.some((f) => f.stale)),
      "data-age-s": ages.length ? String(Math.round(Math.min(...ages))) : "" };
  }
}
