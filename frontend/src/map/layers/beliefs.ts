/**
 * Whale beliefs from the latest `beliefs` snapshot: each candidate as a circle of its position sd (metres)
 * and a marker sized by its weight, coloured by the belief's status; particle clouds when the snapshot
 * carries particles. With no snapshot nothing is drawn (never a placeholder).
 */
import L from "leaflet";
import { ageFade } from "../../state/selectors";
import type { Belief, BeliefSnapshot, Candidate } from "../../state/types";
import { escapeHtml } from "../../ui/dom";
import { nearestHit } from "../hit";
import type { MapLayer, RenderContext, Renderers } from "../layer";
import { ParticleCanvas } from "./particle_canvas";

interface CandidateMarker { b: Belief; i: number; c: Candidate; marker: L.CircleMarker }

export class BeliefsLayer implements MapLayer {
  readonly id = "beliefs";
  readonly label = "Whale candidates";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private drawn: BeliefSnapshot | null = null;
  private key = "";
  private candidates = 0;
  private markers: CandidateMarker[] = [];

  /** `onCandidate`: a candidate was tapped (the map's own click does not fire then). */
  constructor(private readonly renderers: Renderers, private readonly fadeWindowS = 300,
    private readonly onCandidate: ((b: Belief, index: number, c: Candidate) => void) | null = null) {}

  update(ctx: RenderContext): void {
    const snap = ctx.state.beliefs;
    const opacity = snap === null ? 1 : ageFade(ctx.stale.beliefsAgeS, this.fadeWindowS, 0.3);
    const key = `${ctx.palette.version}|${Math.round(opacity * 10)}|${ctx.refLon}`;
    if (snap === this.drawn && key === this.key) return;
    this.drawn = snap;
    this.key = key;
    this.layer.clearLayers();
    this.candidates = 0;
    this.markers = [];
    if (snap === null) return;
    for (const b of snap.beliefs) {
      const color = ctx.palette.status[b.status] ?? ctx.palette.status.unknown;
      for (const [i, c] of b.candidates.entries()) {
        if (c.sd_m > 0) {
          L.circle(ctx.ll(c.lat, c.lon), { radius: c.sd_m, renderer: this.renderers.data, interactive: false, color,
            weight: 1, opacity: 0.6 * opacity, fillColor: color, fillOpacity: 0.08 * opacity }).addTo(this.layer);
        }
        const w = Math.max(0, Math.min(1, c.weight));
        const marker = L.circleMarker(ctx.ll(c.lat, c.lon), { radius: 6 + 16 * Math.sqrt(w), renderer: this.renderers.data, color,
          weight: 2, opacity, fillColor: color, fillOpacity: 0.35 * opacity })
          .bindTooltip(`${escapeHtml(b.id)}#${i} · ${escapeHtml(b.status)} · ${Math.round(w * 100)} % · ±${Math.round(c.sd_m)} m`)
          .addTo(this.layer);
        if (this.onCandidate) {
          const cb = this.onCandidate;
          marker.on("click", (e: L.LeafletMouseEvent) => {
            L.DomEvent.stopPropagation(e);
            const hit = this.nearest(ctx.map, e.containerPoint) ?? { b, i, c, marker };
            cb(hit.b, hit.i, hit.c);
          });
        }
        this.markers.push({ b, i, c, marker });
        this.candidates++;
      }
    }
  }

  /** The candidate a tap at `at` means: the nearest centre among the markers it touches (see map/hit.ts). */
  private nearest(map: L.Map, at: L.Point): CandidateMarker | null {
    const tolerance = this.renderers.data.options.tolerance ?? 0;
    const i = nearestHit(this.markers.map((m) => {
      const p = map.latLngToContainerPoint(m.marker.getLatLng());
      return { x: p.x, y: p.y, reach: m.marker.getRadius() + (m.marker.options.weight ?? 0) / 2 + tolerance };
    }), at.x, at.y);
    return i === null ? null : this.markers[i];
  }

  count(): number {
    return this.candidates;
  }

  attrs(): Record<string, string> {
    return { "data-beliefs": String(this.drawn?.beliefs.length ?? 0) };
  }
}

export class ParticlesLayer implements MapLayer {
  readonly id = "particles";
  readonly label = "Particles";
  readonly defaultOn = true;
  readonly layer = new ParticleCanvas();
  private drawn: BeliefSnapshot | null = null;
  private key = "";
  private points = 0;

  update(ctx: RenderContext): void {
    const snap = ctx.state.beliefs;
    const opacity = ageFade(ctx.stale.beliefsAgeS, 300, 0.3);
    const key = `${ctx.palette.version}|${Math.round(opacity * 10)}|${ctx.refLon}`;
    if (snap === this.drawn && key === this.key) return;
    this.drawn = snap;
    this.key = key;
    const clouds = (snap?.beliefs ?? []).filter((b) => b.particles.length > 0).map((b) => ({
      points: b.particles, color: ctx.palette.status[b.status] ?? ctx.palette.particle, opacity: 0.8 * opacity,
    }));
    this.points = clouds.reduce((n, c) => n + c.points.length, 0);
    this.layer.setClouds(clouds, ctx.ll);
  }

  count(): number {
    return this.points;
  }
}
