/**
 * The boat marker: an arrow along the true heading (or course over ground), a dot when neither is known.
 * A DOM marker so tests and screen readers can find it: data-testid="boat-marker" with data-heading/-stale.
 */
import L from "leaflet";
import type { MapLayer, RenderContext } from "../layer";

function iconHtml(heading: number | null, stale: boolean, ageS: number | null): string {
  const rot = heading === null ? 0 : heading;
  const shape = heading === null
    ? '<circle cx="20" cy="20" r="8" />'
    : '<path d="M20 3 L31 34 L20 27 L9 34 Z" />';
  const title = `Boat${heading === null ? "" : `, heading ${Math.round(heading)}°`}${ageS === null ? "" : `, fix ${Math.round(ageS)} s old`}`;
  return `<div class="boat-marker${stale ? " is-stale" : ""}" data-testid="boat-marker" role="img" aria-label="${title}"
    data-heading="${heading === null ? "" : heading.toFixed(1)}" data-stale="${stale}">
    <svg viewBox="0 0 40 40" width="40" height="40" style="transform: rotate(${rot}deg)">${shape}</svg></div>`;
}

export class BoatLayer implements MapLayer {
  readonly id = "boat";
  readonly label = "Boat";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private marker: L.Marker | null = null;
  private key = "";

  update(ctx: RenderContext): void {
    const boat = ctx.state.boat;
    if (!boat) {
      if (this.marker) { this.layer.removeLayer(this.marker); this.marker = null; this.key = ""; }
      return;
    }
    const heading = boat.heading_deg ?? boat.cog_deg;
    const ageBucket = ctx.stale.boatAgeS === null ? -1 : Math.floor(ctx.stale.boatAgeS / 5);
    const key = `${heading}|${ctx.stale.boat}|${ageBucket}`;
    if (!this.marker) {
      this.marker = L.marker(ctx.ll(boat.lat, boat.lon), { keyboard: false, interactive: false, zIndexOffset: 1000,
        icon: L.divIcon({ className: "boat-icon", html: iconHtml(heading, ctx.stale.boat, ctx.stale.boatAgeS),
          iconSize: [40, 40], iconAnchor: [20, 20] }) }).addTo(this.layer);
      this.key = key;
      return;
    }
    this.marker.setLatLng(ctx.ll(boat.lat, boat.lon));
    if (key !== this.key) {
      this.key = key;
      this.marker.setIcon(L.divIcon({ className: "boat-icon", html: iconHtml(heading, ctx.stale.boat, ctx.stale.boatAgeS),
        iconSize: [40, 40], iconAnchor: [20, 20] }));
    }
  }

  count(): number {
    return this.marker ? 1 : 0;
  }
}
