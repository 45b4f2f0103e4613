/**
 * Acoustic AOA fans as mirror pairs: every detection is drawn on BOTH of its world bearings
 * (heading +- angle) from the towed array's position, as a wedge of +- std (a line when std is unknown),
 * fading with age over the acoustic window. One Leaflet group per batch, kept across redraws.
 */
import L from "leaflet";
import { destination, wedge } from "../../geo/geodesy";
import { ageFade } from "../../state/selectors";
import type { AcousticBatch } from "../../state/types";
import type { MapLayer, RenderContext, Renderers } from "../layer";

export interface FanParams {
  /** fan length from the array, metres */
  lengthM: number;
  /** age (s) over which a fan fades to its floor opacity */
  fadeWindowS: number;
  /** clamp of the drawn wedge half-width, degrees */
  minHalfWidthDeg: number;
  maxHalfWidthDeg: number;
}

export const DEFAULT_FANS: FanParams = { lengthM: 4000, fadeWindowS: 600, minHalfWidthDeg: 0.5, maxHalfWidthDeg: 15 };

interface Drawn {
  group: L.FeatureGroup;
  batch: AcousticBatch;
  bucket: number;
  newest: boolean;
}

export class AcousticFansLayer implements MapLayer {
  readonly id = "fans";
  readonly label = "Bearings (mirror pairs)";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private readonly drawn = new Map<number, Drawn>();
  private paletteVersion = -1;
  private refLon = NaN;
  private pairs = 0;

  constructor(private readonly renderers: Renderers, private readonly p: FanParams = DEFAULT_FANS) {}

  update(ctx: RenderContext): void {
    const batches = ctx.state.acoustic;
    const wanted = new Set(batches.map((b) => b.seq));
    if (ctx.refLon !== this.refLon) {
      // the map's reference longitude moved: every fan is redrawn at its new copy
      this.refLon = ctx.refLon;
      wanted.clear();
    }
    for (const [seq, d] of this.drawn) {
      if (!wanted.has(seq)) { this.layer.removeLayer(d.group); this.drawn.delete(seq); }
    }
    const restyleAll = ctx.palette.version !== this.paletteVersion;
    this.paletteVersion = ctx.palette.version;
    const ref = ctx.now ?? (batches.length ? batches[batches.length - 1].t : 0);
    const newestSeq = batches.length ? batches[batches.length - 1].seq : -1;
    this.pairs = 0;
    for (const batch of batches) {
      this.pairs += batch.bearings.length;
      const opacity = ageFade(ref - batch.t, this.p.fadeWindowS);
      const bucket = Math.round(opacity * 20);
      const newest = batch.seq === newestSeq;
      const d = this.drawn.get(batch.seq);
      if (!d) {
        const group = this.build(batch, ctx, opacity, newest);
        group.addTo(this.layer);
        this.drawn.set(batch.seq, { group, batch, bucket, newest });
      } else if (restyleAll || d.bucket !== bucket || d.newest !== newest) {
        d.bucket = bucket;
        d.newest = newest;
        const wedgeStyle = this.style(ctx, opacity, true, newest), lineStyle = this.style(ctx, opacity, false, newest);
        d.group.eachLayer((l) => (l as L.Path).setStyle(l instanceof L.Polygon ? wedgeStyle : lineStyle));
        if (newest) d.group.bringToFront();
      }
    }
  }

  /** Older fans are faint (many overlap: the density shows where bearings agree); the newest batch stands out. */
  private style(ctx: RenderContext, opacity: number, isWedge: boolean, newest: boolean): L.PathOptions {
    const stroke = { color: ctx.palette.fan, weight: newest ? 2 : isWedge ? 0.6 : 1.2, opacity: (newest ? 1 : 0.45) * opacity };
    return isWedge
      ? { ...stroke, fillColor: ctx.palette.fanStd, fillOpacity: (newest ? 0.3 : 0.05) * opacity }
      : stroke;
  }

  private build(batch: AcousticBatch, ctx: RenderContext, opacity: number, newest: boolean): L.FeatureGroup {
    const g = L.featureGroup();
    const { lat, lon } = batch.array;
    for (const [b1, b2, std] of batch.bearings) {
      for (const b of [b1, b2]) {
        if (std !== null && std > 0) {
          const half = Math.min(this.p.maxHalfWidthDeg, Math.max(this.p.minHalfWidthDeg, std));
          L.polygon(wedge(lat, lon, b, half, this.p.lengthM).map((p) => ctx.ll(...p)), { renderer: this.renderers.data,
            interactive: false, ...this.style(ctx, opacity, true, newest) }).addTo(g);
        } else {
          L.polyline([ctx.ll(lat, lon), ctx.ll(...destination(lat, lon, b, this.p.lengthM))], {
            renderer: this.renderers.data, interactive: false, ...this.style(ctx, opacity, false, newest) }).addTo(g);
        }
      }
    }
    return g;
  }

  /** detections (mirror pairs) currently drawn */
  count(): number {
    return this.pairs;
  }

  attrs(): Record<string, string> {
    let newest = -1;
    for (const seq of this.drawn.keys()) newest = Math.max(newest, seq);
    return { "data-batches": String(this.drawn.size), "data-lines": String(this.pairs * 2),
      "data-newest-seq": String(newest) };
  }
}
