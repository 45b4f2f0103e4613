/**
 * One replay map pane: the console's own MapView (same layers as live) drawn from a rebuilt frame, the belief
 * snapshot in force fetched by seq (cached), a highlight ring layer, and hover/tap picking of whale groups.
 */
import L from "leaflet";
import { MapView } from "../map/map_view";
import { isObj, parseBeliefs } from "../state/parse";
import type { BeliefSnapshot, ConsoleState } from "../state/types";
import { h, setAttrs, setText } from "../ui/dom";
import { nearestBelief } from "./pick";
import { snapshotAt } from "./timeline_model";

const CACHE = 48;
const HOVER_PX = 24;

export interface ReplayMapOptions {
  testid: string;
  title: string;
  initialBounds: L.LatLngBoundsLiteral;
  /** GET the snapshot in force at t: {seq, t, snapshot} */
  fetchAt: (t: number) => Promise<unknown>;
  onHover: (belief: string | null) => void;
  onPick: (belief: string) => void;
  /** a fetched snapshot arrived (redraw) */
  onLoaded: () => void;
}

export class ReplayMap {
  readonly el: HTMLElement;
  readonly view: MapView;
  readonly status: HTMLElement;
  readonly titleEl: HTMLElement;
  private readonly ring = L.layerGroup();
  private snaps: [number, number][] = [];
  private readonly cache = new Map<number, BeliefSnapshot | null>();
  private wanted = -1;
  private inflight = new Set<number>();
  /** bumped by reset(): answers to requests made before it are dropped */
  private generation = 0;
  shownSeq = -1;
  private state: ConsoleState | null = null;
  private hl: string | null = null;
  error: string | null = null;

  /** The pane is appended to `host` (in the page) before the map is built. */
  constructor(private readonly o: ReplayMapOptions, host: HTMLElement) {
    const mapEl = h("div", { class: "replay-map-canvas", "data-testid": o.testid });
    this.titleEl = h("div", { class: "replay-pane-title" }, o.title);
    this.status = h("div", { class: "replay-pane-status", "data-testid": `${o.testid}-beliefs`, "data-seq": "-1",
      "data-t": "", "data-count": "0", "data-beliefs": "0" }, "");
    this.el = h("div", { class: "replay-pane" }, h("div", { class: "replay-pane-head" }, this.titleEl, this.status),
      mapEl);
    host.append(this.el);
    this.view = new MapView(mapEl, { initialBounds: o.initialBounds, boatZoom: 13,
      onCandidate: (b) => o.onPick(b.id), nowMs: () => performance.now() });
    for (const l of this.view.layers) this.view.setVisible(l.id, l.defaultOn);
    this.ring.addTo(this.view.map);
    this.view.map.on("mousemove", (e: L.LeafletMouseEvent) => o.onHover(this.beliefNear(e.containerPoint)));
    this.view.map.on("mouseout", () => o.onHover(null));
    void this.view.loadBasemap();
  }

  setSnapshots(snaps: [number, number][]): void {
    this.snaps = snaps;
  }

  /** Forget cached snapshots (another encounter or what-if run: seqs mean something else now). */
  reset(): void {
    this.generation++;
    this.cache.clear();
    this.inflight.clear();
    this.shownSeq = -1;
    this.wanted = -1;
  }

  /** The snapshot shown at t: cached, else fetched (the previous one stays drawn until it arrives). */
  beliefsAt(t: number): BeliefSnapshot | null {
    const s = snapshotAt(this.snaps, t);
    if (s === null) { this.wanted = -1; this.shownSeq = -1; return null; }
    const [st, seq] = s;
    this.wanted = seq;
    if (this.cache.has(seq)) { this.shownSeq = seq; return this.cache.get(seq) ?? null; }
    if (!this.inflight.has(seq)) {
      this.inflight.add(seq);
      const gen = this.generation;
      this.o.fetchAt(st).then((body) => {
        if (gen !== this.generation) return;
        this.remember(seq, isObj(body) ? parseBeliefs(body.snapshot) : null);
        this.error = null;
      }, (err: Error) => { if (gen === this.generation) this.error = err.message; }).finally(() => {
        if (gen !== this.generation) return;
        this.inflight.delete(seq);
        if (this.wanted === seq) this.o.onLoaded();
      });
    }
    return this.shownSeq >= 0 ? this.cache.get(this.shownSeq) ?? null : null;
  }

  private remember(seq: number, snap: BeliefSnapshot | null): void {
    this.cache.set(seq, snap);
    for (const old of this.cache.keys()) {
      if (this.cache.size <= CACHE) break;
      if (old !== this.shownSeq && old !== seq) this.cache.delete(old);
    }
  }

  /** Draw a frame (t: replay time, the map's "now"). */
  render(state: ConsoleState, t: number): void {
    this.state = state;
    this.view.render(state, t);
    const b = state.beliefs;
    const count = b ? b.beliefs.reduce((n, x) => n + x.candidates.length, 0) : 0;
    setAttrs(this.status, { "data-seq": String(b ? this.shownSeq : -1), "data-t": b ? String(b.t) : "",
      "data-count": String(count), "data-beliefs": String(b?.beliefs.length ?? 0) });
    setText(this.status, this.error ? `⚠ ${this.error}` : b
      ? `${b.beliefs.length} group${b.beliefs.length === 1 ? "" : "s"}: ${b.beliefs.map((x) => `${x.id} ${x.status}`).join(", ")}`
      : "no belief yet");
    this.drawRing();
  }

  /** Ring the candidates of one belief (hover on the timeline or the map), or clear with null. */
  highlight(belief: string | null): void {
    if (belief === this.hl) return;
    this.hl = belief;
    this.drawRing();
  }

  private drawRing(): void {
    this.ring.clearLayers();
    const b = this.hl === null ? undefined : this.state?.beliefs?.beliefs.find((x) => x.id === this.hl);
    if (!b) return;
    const color = getComputedStyle(document.body).getPropertyValue("--focus").trim() || "#ff922b";
    for (const c of b.candidates) {
      L.circleMarker(this.view.ll(c.lat, c.lon), { radius: 28, color, interactive: false, weight: 3, fill: false })
        .addTo(this.ring);
    }
  }

  private beliefNear(pt: L.Point): string | null {
    const pts = (this.state?.beliefs?.beliefs ?? []).flatMap((b) => b.candidates.map((c) => {
      const p = this.view.map.latLngToContainerPoint(this.view.ll(c.lat, c.lon));
      return { x: p.x, y: p.y, belief: b.id };
    }));
    return nearestBelief(pts, pt.x, pt.y, HOVER_PX);
  }

  candidates(): { belief: string; index: number; lat: number; lon: number; weight: number }[] {
    return (this.state?.beliefs?.beliefs ?? []).flatMap((b) =>
      b.candidates.map((c, i) => ({ belief: b.id, index: i, lat: c.lat, lon: c.lon, weight: c.weight })));
  }

  invalidate(): void {
    this.view.map.invalidateSize();
  }

  destroy(): void {
    this.view.map.remove();
    this.el.remove();
  }
}
