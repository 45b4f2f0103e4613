/**
 * Offline base map: GSHHG full-resolution coast (basemap/coast.geojson, clipped to its bbox at build time)
 * over Natural Earth 50m land (basemap/land50m.geojson). Both are drawn on the base canvas.
 * The coarse land is drawn only when it adds something: zoomed out (below `fineZoom`) or when the view
 * reaches outside the GSHHG bbox; inside the bbox at close zoom its rough outline would misplace the shore.
 * Each polygon is drawn at the copy of its longitudes nearest the map's reference (lon_frame.ts placeFeatures),
 * rebuilt when the reference moves, so land across 180 deg is whole wherever the boat is.
 */
import L from "leaflet";
import type { FeatureCollection } from "geojson";
import type { MapLayer, RenderContext, Renderers } from "../layer";
import { nearLon } from "../../geo/geodesy";
import { placeFeatures, tornPolygons } from "../lon_frame";

export interface CoastManifest {
  bbox: { west: number; south: number; east: number; north: number };
  polygons: number;
  vertices: number;
}

async function getJson<T>(url: string): Promise<T | null> {
  try {
    const res = await fetch(url, { cache: "force-cache" });
    return res.ok ? (await res.json()) as T : null;
  } catch {
    return null;
  }
}

export class BasemapLayer implements MapLayer {
  readonly id = "coast";
  readonly label = "Coastline";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private coast: L.GeoJSON | null = null;
  private land: L.GeoJSON | null = null;
  private coastBounds: L.LatLngBounds | null = null;
  private coastData: FeatureCollection | null = null;
  private landData: FeatureCollection | null = null;
  private placedRef = NaN;
  private torn = 0;
  private features = 0;
  private landShown = false;
  private paletteVersion = -1;
  manifest: CoastManifest | null = null;

  constructor(private readonly renderers: Renderers, private readonly fineZoom = 9, private readonly base = "basemap/") {}

  /** Fetch the GeoJSON files (local, shipped in dist/basemap). Resolves with the coast manifest, if any. */
  async load(ctx: () => RenderContext): Promise<CoastManifest | null> {
    const [manifest, coast, land] = await Promise.all([
      getJson<CoastManifest>(`${this.base}coast.manifest.json`),
      getJson<FeatureCollection>(`${this.base}coast.geojson`),
      getJson<FeatureCollection>(`${this.base}land50m.geojson`),
    ]);
    this.manifest = manifest;
    this.landData = land;
    this.coastData = coast;
    this.features = coast?.features.length ?? 0;
    const c = ctx();
    this.place(c);
    this.paletteVersion = c.palette.version;
    this.update(c);
    return manifest;
  }

  /** (Re)build the GeoJSON layers with every polygon at its copy nearest the map's reference longitude. */
  private place(c: RenderContext): void {
    this.placedRef = c.refLon;
    this.layer.clearLayers();
    this.landShown = false;
    const land = this.landData === null ? null : placeFeatures(this.landData, c.refLon);
    const coast = this.coastData === null ? null : placeFeatures(this.coastData, c.refLon);
    this.torn = tornPolygons(land) + tornPolygons(coast);
    this.land = land === null ? null : L.geoJSON(land, this.options({ style: () => this.landStyle(c) }));
    this.coast = coast === null ? null
      : L.geoJSON(coast, this.options({ style: (f) => this.coastStyle(c, f?.properties?.level) }));
    this.coast?.addTo(this.layer);
    const b = this.manifest?.bbox;
    if (this.coast !== null && b) {
      const east = b.east < b.west ? b.east + 360 : b.east; // a box across 180 deg (west east of east)
      const shift = nearLon((b.west + east) / 2, c.refLon) - (b.west + east) / 2;
      this.coastBounds = L.latLngBounds([b.south, b.west + shift], [b.north, east + shift]);
    }
  }

  /** GeoJSON options; Leaflet passes them on to each polygon it creates, so the renderer applies too. */
  private options(o: L.GeoJSONOptions): L.GeoJSONOptions {
    return { ...o, interactive: false, renderer: this.renderers.base } as L.GeoJSONOptions;
  }

  private landStyle(ctx: RenderContext): L.PathOptions {
    return { stroke: true, color: ctx.palette.coast, weight: 0.6, opacity: 0.5, fill: true,
      fillColor: ctx.palette.landCoarse, fillOpacity: 1 };
  }

  private coastStyle(ctx: RenderContext, level: unknown): L.PathOptions {
    const water = level === 2 || level === 4;
    return { stroke: true, color: ctx.palette.coast, weight: 1, opacity: 0.9, fill: true,
      fillColor: water ? ctx.palette.lake : ctx.palette.land, fillOpacity: 1 };
  }

  update(ctx: RenderContext): void {
    if ((this.landData !== null || this.coastData !== null) && ctx.refLon !== this.placedRef) this.place(ctx);
    if (ctx.palette.version !== this.paletteVersion) {
      this.paletteVersion = ctx.palette.version;
      this.land?.setStyle(() => this.landStyle(ctx));
      this.coast?.setStyle((f) => this.coastStyle(ctx, f?.properties?.level));
    }
    const wantLand = this.land !== null && (ctx.map.getZoom() < this.fineZoom || this.coastBounds === null
      || !this.coastBounds.contains(ctx.map.getBounds()));
    if (wantLand === this.landShown || this.land === null) return;
    this.landShown = wantLand;
    if (wantLand) {
      this.land.addTo(this.layer);
      this.land.bringToBack();
    } else {
      this.layer.removeLayer(this.land);
    }
  }

  count(): number {
    return this.features;
  }

  attrs(): Record<string, string> {
    return { "data-land": this.landShown ? "shown" : "hidden", "data-vertices": String(this.manifest?.vertices ?? 0),
      "data-torn-polygons": String(this.torn) };
  }
}
