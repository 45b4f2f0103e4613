/** The contract every map layer module fulfils: one module per layer, toggled by the layer panel. */
import type L from "leaflet";
import type { Staleness } from "../state/selectors";
import type { ConsoleState } from "../state/types";
import type { Palette } from "./palette";

export interface RenderContext {
  state: ConsoleState;
  /** estimated server clock now (s), or null before the first message */
  now: number | null;
  stale: Staleness;
  map: L.Map;
  palette: Palette;
  /** where to draw a WGS84 position on the map's plane (lon_frame.ts): [lat, the copy of lon nearest the view] */
  ll: (lat: number, lon: number) => L.LatLngTuple;
  /** the map's reference longitude (frame degrees); `ll` changes only when it does, so it belongs in every cache
   * of drawn positions */
  refLon: number;
}

export interface MapLayer {
  /** stable id: used in data-testid="layer-<id>" / "toggle-<id>" and the saved toggle state */
  id: string;
  label: string;
  defaultOn: boolean;
  /** what the toggle adds to / removes from the map */
  layer: L.Layer;
  /** redraw from the current state (called on state changes, view changes and a 1 s tick) */
  update(ctx: RenderContext): void;
  /** items currently drawn, for the count shown beside the toggle (data-count) */
  count(): number;
  /** extra data-* attributes for the layer's status element */
  attrs?(): Record<string, string>;
}

export interface Renderers {
  /** canvas for the base map (coast, land), in its own pane below everything */
  base: L.Canvas;
  /** canvas for graticule and range rings */
  grid: L.Canvas;
  /** canvas for live data (track, fans, beliefs) */
  data: L.Canvas;
}
