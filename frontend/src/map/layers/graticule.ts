/**
 * Graticule: meridians and parallels at a spacing chosen from the zoom (about `targetPx` apart),
 * labelled at the view's left and bottom edges, so open ocean still shows position and motion.
 */
import L from "leaflet";
import { formatDm, wrapLon } from "../../geo/geodesy";
import { graticuleStep } from "../grid_steps";
import type { MapLayer, RenderContext, Renderers } from "../layer";


export class GraticuleLayer implements MapLayer {
  readonly id = "graticule";
  readonly label = "Grid";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private key = "";
  private lines = 0;

  constructor(private readonly renderers: Renderers) {}

  update(ctx: RenderContext): void {
    const map = ctx.map;
    const b = map.getBounds();
    const size = map.getSize();
    const step = graticuleStep((b.getEast() - b.getWest()) / Math.max(1, size.x));
    const key = `${b.toBBoxString()}|${ctx.palette.version}`;
    if (key === this.key) return;
    this.key = key;
    this.layer.clearLayers();
    const style: L.PolylineOptions = { renderer: this.renderers.grid, interactive: false, color: ctx.palette.graticule,
      weight: 1, opacity: 0.55, dashArray: "4 6" };
    const south = Math.max(-85, b.getSouth()), north = Math.min(85, b.getNorth());
    const west = b.getWest(), east = b.getEast();
    // labels clear of the zoom buttons (top left) and the scale/attribution (bottom)
    const labelLon = map.containerPointToLatLng([64, 0]).lng;
    const labelLat = Math.max(south, map.containerPointToLatLng([0, size.y - 40]).lat);
    this.lines = 0;
    for (let lon = Math.ceil(west / step) * step; lon <= east; lon += step) {
      L.polyline([[south, lon], [north, lon]], style).addTo(this.layer);
      this.label_(lon, [labelLat, lon], "lon", "graticule-label graticule-label--lon");
      this.lines++;
    }
    for (let lat = Math.ceil(south / step) * step; lat <= north; lat += step) {
      L.polyline([[lat, west], [lat, east]], style).addTo(this.layer);
      this.label_(lat, [lat, labelLon], "lat", "graticule-label graticule-label--lat");
      this.lines++;
    }
  }

  private label_(value: number, at: L.LatLngExpression, axis: "lat" | "lon", cls: string): void {
    // grid longitudes are the map plane's (east of 180 deg: 180.5); the label is the WGS84 one
    const rounded = Math.round((axis === "lon" ? wrapLon(value) : value) * 3600) / 3600;
    L.marker(at, {
      interactive: false, keyboard: false,
      icon: L.divIcon({ className: cls, html: `<span>${formatDm(rounded, axis)}</span>`, iconSize: undefined }),
    }).addTo(this.layer);
  }

  count(): number {
    return this.lines;
  }
}
