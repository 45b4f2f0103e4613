/**
 * The UAV: a DOM marker (data-testid="uav-marker": data-heading, data-alt, data-lat, data-lon, data-link,
 * data-airborne) with an arrow along its heading and its altitude beside it, greyed with a red ring when the
 * link is lost; and its track while airborne (from uav_telemetry since this tablet connected), split into
 * flights where the track has a gap of more than a minute.
 */
import L from "leaflet";
import { linkState, uavView } from "../../state/uav";
import type { TrackPoint } from "../../state/types";
import type { MapLayer, RenderContext, Renderers } from "../layer";

function iconHtml(heading: number | null, alt: number | null, link: string, airborne: boolean, lat: number,
  lon: number): string {
  const rot = heading ?? 0;
  const label = `UAV${alt === null ? "" : `, ${alt.toFixed(0)} m`}${heading === null ? "" : `, heading ${Math.round(heading)}°`}, link ${link}`;
  return `<div class="uav-marker${link === "ok" ? "" : " is-lost"}${airborne ? " is-airborne" : ""}" data-testid="uav-marker"
    role="img" aria-label="${label}" data-heading="${heading === null ? "" : heading.toFixed(1)}"
    data-alt="${alt === null ? "" : alt.toFixed(2)}" data-lat="${lat.toFixed(7)}" data-lon="${lon.toFixed(7)}"
    data-link="${link}" data-airborne="${airborne}">
    <svg viewBox="0 0 40 40" width="40" height="40" style="transform: rotate(${rot}deg)">
      <circle class="ring" cx="20" cy="20" r="17" /><path d="M20 5 L29 30 L20 24 L11 30 Z" /></svg>
    <span class="uav-alt">${alt === null ? "" : `${alt.toFixed(0)} m`}</span></div>`;
}

export class UavLayer implements MapLayer {
  readonly id = "uav";
  readonly label = "UAV";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private marker: L.Marker | null = null;
  private key = "";

  constructor(private readonly nowMs: () => number) {}

  update(ctx: RenderContext): void {
    const v = uavView(ctx.state.uav);
    if (v === null || v.lat === null || v.lon === null) {
      if (this.marker) { this.layer.removeLayer(this.marker); this.marker = null; this.key = ""; }
      return;
    }
    const link = linkState(ctx.state, this.nowMs());
    const key = `${v.heading_deg?.toFixed(0)}|${v.alt_m?.toFixed(1)}|${link}|${v.airborne}|${v.lat.toFixed(6)}|${v.lon.toFixed(6)}`;
    const icon = () => L.divIcon({ className: "uav-icon", iconSize: [40, 40], iconAnchor: [20, 20],
      html: iconHtml(v.heading_deg, v.alt_m, link, v.airborne, v.lat as number, v.lon as number) });
    if (!this.marker) {
      this.marker = L.marker(ctx.ll(v.lat, v.lon), { keyboard: false, interactive: false, zIndexOffset: 2000, icon: icon() })
        .addTo(this.layer);
      this.key = key;
      return;
    }
    this.marker.setLatLng(ctx.ll(v.lat, v.lon));
    if (key !== this.key) {
      this.key = key;
      this.marker.setIcon(icon());
    }
  }

  count(): number {
    return this.marker ? 1 : 0;
  }
}

/** Split a track where consecutive points are more than `gapS` apart (separate flights); `ll` places a point. */
export function splitFlights(track: TrackPoint[], gapS: number,
  ll: (lat: number, lon: number) => L.LatLngTuple): L.LatLngTuple[][] {
  const out: L.LatLngTuple[][] = [];
  let cur: L.LatLngTuple[] = [];
  let lastT = -Infinity;
  for (const [t, lon, lat] of track) {
    if (t - lastT > gapS && cur.length) { out.push(cur); cur = []; }
    cur.push(ll(lat, lon));
    lastT = t;
  }
  if (cur.length) out.push(cur);
  return out;
}

export class UavTrackLayer implements MapLayer {
  readonly id = "uav-track";
  readonly label = "UAV track";
  readonly defaultOn = true;
  readonly layer: L.Polyline;
  private drawn: TrackPoint[] | null = null;
  private refLon = NaN;
  private paletteVersion = -1;

  constructor(renderers: Renderers) {
    this.layer = L.polyline([], { renderer: renderers.data, interactive: false, weight: 3, dashArray: "2 6",
      lineCap: "round" });
  }

  update(ctx: RenderContext): void {
    if (ctx.state.uavTrack !== this.drawn || ctx.refLon !== this.refLon) {
      this.drawn = ctx.state.uavTrack;
      this.refLon = ctx.refLon;
      this.layer.setLatLngs(splitFlights(this.drawn, 60, ctx.ll));
    }
    if (ctx.palette.version !== this.paletteVersion) {
      this.paletteVersion = ctx.palette.version;
      this.layer.setStyle({ color: ctx.palette.uavTrack, opacity: 0.9 });
    }
  }

  count(): number {
    return this.drawn?.length ?? 0;
  }
}
