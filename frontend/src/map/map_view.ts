/**
 * The Leaflet map: no tile layer (the plain background is the sea), three canvas renderers in their own
 * panes (base map, grid, live data), and the layer modules. `render` redraws every visible layer.
 */
import L from "leaflet";
import { initialState } from "../state/reducer";
import { staleness } from "../state/selectors";
import type { ConsoleState } from "../state/types";
import type { MapLayer, RenderContext, Renderers } from "./layer";
import { readPalette, type Palette } from "./palette";
import { AcousticFansLayer } from "./layers/acoustic_fans";
import { BasemapLayer } from "./layers/basemap";
import { BeliefsLayer, ParticlesLayer } from "./layers/beliefs";
import { BoatLayer } from "./layers/boat";
import { BoatTrackLayer } from "./layers/boat_track";
import { ClusterFansLayer } from "./layers/cluster_fans";
import { GraticuleLayer } from "./layers/graticule";
import { OperatingAreaLayer } from "./layers/operating_area";
import { RangeRingsLayer } from "./layers/range_rings";
import { ReachLayer } from "./layers/reach";
import { TargetsLayer } from "./layers/targets";
import { UavLayer, UavTrackLayer } from "./layers/uav";
import { nearLon, wrapLon } from "../geo/geodesy";
import { leftInner } from "./follow";
import { anchorRef } from "./lon_frame";
import type { ConfirmSpec } from "../control/confirm";
import type { Belief, Candidate } from "../state/types";

export interface MapViewOptions {
  /** initial view before any data: [[south, west], [north, east]] */
  initialBounds: L.LatLngBoundsLiteral;
  /** zoom used when centring on the boat */
  boatZoom: number;
  /** a tap on the map (not on a candidate): [lat, lon] */
  onMapClick?: (lat: number, lon: number) => void;
  /** a tap on a whale candidate */
  onCandidate?: (b: Belief, index: number, c: Candidate) => void;
  /** the action awaiting confirmation (its target is drawn) */
  pending?: () => ConfirmSpec | null;
  /** client monotonic ms (telemetry silence is judged on it) */
  nowMs?: () => number;
  /** true while the map must not move on its own (the operator is picking a point or confirming an action) */
  holdStill?: () => boolean;
  /** following the boat turned on (the Boat button) or off (the operator dragged the map) */
  onFollow?: (on: boolean) => void;
}

export class MapView {
  readonly map: L.Map;
  readonly renderers: Renderers;
  readonly layers: MapLayer[];
  readonly basemap: BasemapLayer;
  private palette: Palette;
  private lastState: ConsoleState | null = null;
  private lastNow: number | null = null;
  private centredOnBoat = false;
  private userMoved = false;
  /** the reference longitude of lon_frame.ts (frame degrees) */
  private refLon: number;
  onRendered: ((layers: MapLayer[]) => void) | null = null;

  constructor(el: HTMLElement, private readonly o: MapViewOptions) {
    this.map = L.map(el, { zoomControl: true, attributionControl: false, preferCanvas: true, minZoom: 2, maxZoom: 17,
      worldCopyJump: false, zoomSnap: 0.5, tapTolerance: 20 });
    this.map.fitBounds(o.initialBounds);
    this.refLon = this.map.getCenter().lng;
    L.control.attribution({ prefix: "Leaflet" }).addAttribution("Coast: GSHHG · Land: Natural Earth").addTo(this.map);
    L.control.scale({ imperial: false, maxWidth: 160 }).addTo(this.map);
    this.map.createPane("basemap").style.zIndex = "250";
    this.map.createPane("grid").style.zIndex = "350";
    this.renderers = {
      base: L.canvas({ pane: "basemap", padding: 0.3 }),
      grid: L.canvas({ pane: "grid", padding: 0.1 }),
      // tolerance: a candidate (the only interactive path) is tappable 16 px beyond its circle, >= 44 px across
      data: L.canvas({ padding: 0.3, tolerance: 16 }),
    };
    this.palette = readPalette();
    this.basemap = new BasemapLayer(this.renderers);
    this.layers = [
      this.basemap,
      new GraticuleLayer(this.renderers),
      new RangeRingsLayer(this.renderers),
      new OperatingAreaLayer(this.renderers),
      new BoatTrackLayer(this.renderers),
      new AcousticFansLayer(this.renderers),
      new ClusterFansLayer(this.renderers),
      new ReachLayer(this.renderers),
      new BeliefsLayer(this.renderers, 300, o.onCandidate ?? null),
      new ParticlesLayer(),
      new UavTrackLayer(this.renderers),
      new TargetsLayer(this.renderers, o.pending ?? (() => null)),
      new BoatLayer(),
      new UavLayer(o.nowMs ?? (() => performance.now())),
    ];
    // the plane's longitude may be any copy (east of 180 deg: 180.2); the crew's pick is the WGS84 one
    this.map.on("click", (e: L.LeafletMouseEvent) => o.onMapClick?.(e.latlng.lat, wrapLon(e.latlng.lng)));
    this.map.on("dragstart", () => { this.userMoved = true; this.o.onFollow?.(false); });
    this.map.on("moveend zoomend", () => this.redraw());
  }

  /** Load the base map files; call once. */
  async loadBasemap(): Promise<void> {
    await this.basemap.load(() => this.context(this.lastState, this.lastNow));
    this.redraw();
  }

  setVisible(id: string, on: boolean): void {
    const l = this.layers.find((x) => x.id === id);
    if (!l) return;
    if (on && !this.map.hasLayer(l.layer)) { l.layer.addTo(this.map); this.redraw(); }
    if (!on && this.map.hasLayer(l.layer)) this.map.removeLayer(l.layer);
  }

  isVisible(id: string): boolean {
    const l = this.layers.find((x) => x.id === id);
    return l !== undefined && this.map.hasLayer(l.layer);
  }

  /** Page coordinates (CSS px) of a position: used by the browser tests to tap a candidate. */
  toPage(lat: number, lon: number): { x: number; y: number } {
    const p = this.map.latLngToContainerPoint(this.ll(lat, lon));
    const r = this.map.getContainer().getBoundingClientRect();
    return { x: r.left + p.x, y: r.top + p.y };
  }

  /** Re-read the theme colours (after a theme switch) and redraw. */
  restyle(): void {
    this.palette = readPalette();
    this.redraw();
  }

  centreOnBoat(): boolean {
    const b = this.lastState?.boat;
    if (!b) return false;
    this.map.setView(this.ll(b.lat, b.lon), Math.max(this.map.getZoom(), this.o.boatZoom));
    this.userMoved = false;
    this.o.onFollow?.(true);
    return true;
  }

  /** Whether the view follows the boat: from the start, and after the Boat button, until the operator drags. */
  following(): boolean {
    return !this.userMoved;
  }

  render(state: ConsoleState, now: number | null): void {
    this.lastState = state;
    this.lastNow = now;
    if (state.boat && !this.centredOnBoat && !this.userMoved) {
      this.centredOnBoat = true;
      this.map.setView(this.ll(state.boat.lat, state.boat.lon), this.o.boatZoom, { animate: false });
    } else if (state.boat && !this.userMoved && !(this.o.holdStill?.() ?? false)) {
      const at = this.ll(state.boat.lat, state.boat.lon);
      const p = this.map.latLngToContainerPoint(at);
      const size = this.map.getSize();
      if (leftInner(p.x, p.y, size.x, size.y)) this.map.panTo(at, { animate: false });  // moveend redraws
    }
    this.redraw();
  }

  private context(state: ConsoleState | null, now: number | null): RenderContext {
    const s = state ?? initialState();
    return { state: s, now, stale: staleness(s, now), map: this.map, palette: this.palette,
      ll: (lat, lon) => this.ll(lat, lon), refLon: this.refLon };
  }

  /** Where a WGS84 position is drawn: its longitude's copy nearest the reference (lon_frame.ts). */
  ll(lat: number, lon: number): L.LatLngTuple {
    return [lat, nearLon(lon, this.refLon)];
  }

  private redraw(): void {
    this.refLon = anchorRef(this.refLon, this.map.getCenter().lng);
    const ctx = this.context(this.lastState, this.lastNow);
    for (const l of this.layers) if (this.map.hasLayer(l.layer)) l.update(ctx);
    this.onRendered?.(this.layers);
  }
}
