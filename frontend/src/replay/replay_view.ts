/**
 * The replay view (#replay): pick a stored encounter, scrub or play it at 1-60x, the map rebuilt at the seek time
 * (stored belief snapshot in force + boat, bearings, UAV and proposals from the logged events), the timeline of
 * status changes and decisions linked to the map, and a what-if run of the same inputs side by side.
 */
import { AuthError } from "../net/api";
import { h, setAttrs, setText } from "../ui/dom";
import * as api from "./api";
import { addEvents, emptyRecording, frameAt, type Recording } from "./frame";
import { clockText, Playback, SPEEDS } from "./player";
import { ReplayMap } from "./replay_map";
import { replayHash } from "./route";
import { parseTimeline, type Timeline } from "./timeline_model";
import { TimelineView, type TimelineSource } from "./timeline_view";
import { WhatIfPanel, parseCatalogue } from "./whatif_panel";
import { whatIfTitle, WhatIfRunner, type RunSummary } from "./whatif_runner";

const MAX_EVENTS = 400_000;
const LIVE_REFRESH_MS = 10_000;
const INITIAL_BOUNDS: [[number, number], [number, number]] = [[14.9, -61.9], [16.0, -60.9]];

export interface ReplayOptions {
  token: string;
  /** encounter and time from the URL (#replay?e=..&t=..) */
  encounter: string | null;
  t: number | null;
  liveEncounter: () => string | null;
  onLive: () => void;
  onAuthLost: (message: string) => void;
}

export class ReplayView {
  readonly el: HTMLElement;
  private readonly select = h("select", { class: "replay-select", "data-testid": "replay-encounter",
    "aria-label": "Encounter" });
  private readonly playBtn = h("button", { type: "button", class: "btn btn-primary", "data-testid": "replay-play",
    "data-playing": "false" }, "Play");
  private readonly speed = h("select", { class: "replay-select", "data-testid": "replay-speed",
    "aria-label": "Speed" }, ...SPEEDS.map((s) => h("option", { value: String(s) }, `${s}×`)));
  private readonly scrubber = h("input", { type: "range", class: "replay-scrubber", "data-testid": "replay-scrubber",
    min: "0", max: "1", step: "any", value: "0", "aria-label": "Replay time" });
  private readonly timeText = h("span", { class: "replay-time", "data-testid": "replay-time", "data-t": "" }, "—");
  private readonly info = h("span", { class: "replay-info", "data-testid": "replay-info", "data-state": "loading" },
    "Loading…");
  private readonly whatifBtn = h("button", { type: "button", class: "btn", "data-testid": "whatif-open" }, "What-if");
  private readonly maps: HTMLElement;
  private readonly rec: ReplayMap;
  private wmap: ReplayMap | null = null;
  private readonly timeline: TimelineView;
  private readonly panel: WhatIfPanel;
  private readonly runner: WhatIfRunner;
  private readonly play = new Playback(0, 1);
  private recording: Recording = emptyRecording();
  private tl: Timeline | null = null;
  private name: string | null = null;
  private run: RunSummary | null = null;
  /** the run whose snapshots the what-if map holds */
  private wmapRun: string | null = null;
  private frame: number | null = null;
  private lastMs = 0;
  private dirty = true;
  private lastUrlMs = 0;
  private loadToken = 0;
  private readonly timers: ReturnType<typeof setInterval>[] = [];
  private syncing = false;

  /** `host`: an element already in the page (Leaflet measures its container when the maps are built). */
  constructor(host: HTMLElement, private readonly o: ReplayOptions) {
    this.play.speed = 10;
    this.speed.value = "10";
    this.maps = h("div", { class: "replay-maps", "data-whatif": "false" });
    this.timeline = new TimelineView({ onSeek: (t) => this.seek(t), onHoverBelief: (b) => this.ring(b) });
    this.panel = new WhatIfPanel((body) => this.startWhatif(body), () => this.showPanel(false));
    this.panel.el.hidden = true;
    this.el = this.layout();
    host.append(this.el);
    this.rec = new ReplayMap({ testid: "replay-map", title: "Recorded", initialBounds: INITIAL_BOUNDS,
      fetchAt: (t) => api.beliefsAt(o.token, this.name ?? "", t), onHover: (b) => this.hover(b),
      onPick: (b) => this.hover(b), onLoaded: () => { this.dirty = true; } }, this.maps);
    this.runner = new WhatIfRunner(o.token, (s) => this.onRun(s), (m) => this.panel.setError(m));
    this.rec.view.map.on("moveend", () => this.sync(this.rec, this.wmap));
    this.debugHook();
  }

  private layout(): HTMLElement {
    const o = this.o;
    const live = h("button", { type: "button", class: "btn", "data-testid": "replay-back" }, "Live");
    live.addEventListener("click", () => o.onLive());
    const reload = h("button", { type: "button", class: "btn", "data-testid": "replay-reload" }, "Reload");
    reload.addEventListener("click", () => void this.refresh());
    const back = h("button", { type: "button", class: "btn", "data-testid": "replay-step-back" }, "−1 min");
    back.addEventListener("click", () => this.seek(this.play.t - 60));
    const fwd = h("button", { type: "button", class: "btn", "data-testid": "replay-step-fwd" }, "+1 min");
    fwd.addEventListener("click", () => this.seek(this.play.t + 60));
    this.playBtn.addEventListener("click", () => this.toggle());
    this.speed.addEventListener("change", () => { this.play.setSpeed(Number(this.speed.value)); });
    for (const ev of ["input", "change"]) this.scrubber.addEventListener(ev, () => this.seek(Number(this.scrubber.value)));
    this.select.addEventListener("change", () => void this.load(this.select.value, null));
    this.whatifBtn.addEventListener("click", () => this.showPanel(this.panel.el.hidden));
    const bar = h("header", { class: "status-bar replay-bar", "data-testid": "replay-bar" },
      h("div", { class: "bar-left" }, h("strong", { class: "brand" }, "Replay"), this.select),
      h("div", { class: "bar-mid" }, this.info),
      h("div", { class: "bar-right" }, reload, this.whatifBtn, live));
    const controls = h("div", { class: "replay-controls" }, this.playBtn, this.speed, back, fwd, this.timeText,
      h("div", { class: "replay-scrub-wrap" }, this.scrubber));
    return h("section", { class: "replay", "data-testid": "replay-view" }, bar,
      h("div", { class: "replay-work" }, h("div", { class: "replay-main" }, this.maps, controls, this.timeline.el),
        this.panel.el));
  }

  private debugHook(): void {
    (window as unknown as { rendezvousReplayDebug: unknown }).rendezvousReplayDebug = {
      t: () => this.play.t, seek: (t: number) => this.seek(t), range: () => [this.play.t0, this.play.t1],
      candidates: () => this.rec.candidates(), whatifCandidates: () => this.wmap?.candidates() ?? [],
      toPage: (lat: number, lon: number) => this.rec.view.toPage(lat, lon),
      whatifToPage: (lat: number, lon: number) => this.wmap?.view.toPage(lat, lon) ?? null,
      hover: (b: string | null) => this.hover(b),
    };
  }

  start(): void {
    document.body.dataset.view = "replay";
    this.lastMs = performance.now();
    const loop = (ms: number) => {
      this.frame = requestAnimationFrame(loop);
      const before = this.play.t;
      this.play.tick(ms - this.lastMs);
      this.lastMs = ms;
      if (this.play.t !== before) this.dirty = true;
      if (this.dirty) this.render();
    };
    this.frame = requestAnimationFrame(loop);
    this.timers.push(setInterval(() => { if (this.name !== null && this.name === this.o.liveEncounter()) void this.refresh(); },
      LIVE_REFRESH_MS));
    api.whatifSettings(this.o.token).then((c) => this.panel.setCatalogue(parseCatalogue(c)), (e) => this.fail(e));
    void this.pickEncounter();
  }

  stop(): void {
    if (this.frame !== null) cancelAnimationFrame(this.frame);
    for (const t of this.timers) clearInterval(t);
    this.runner.stop();
    this.rec.destroy();
    this.wmap?.destroy();
    this.el.remove();
  }

  invalidate(): void {
    this.rec.invalidate();
    this.wmap?.invalidate();
  }

  private fail(err: unknown): void {
    if (err instanceof AuthError && err.status === 401) { this.o.onAuthLost(err.message); return; }
    setAttrs(this.info, { "data-state": "error" });
    setText(this.info, `⚠ ${(err as Error).message}`);
  }

  private async pickEncounter(): Promise<void> {
    try {
      const list = (await api.encounters(this.o.token)).filter((e) => e.events > 0);
      this.select.replaceChildren(...list.map((e) => h("option", { value: e.name },
        `${e.name} (${e.kind ?? "?"}, ${e.events} events)`)));
      const live = this.o.liveEncounter();
      const want = [this.o.encounter, live, list[list.length - 1]?.name].find((n) => n && list.some((e) => e.name === n));
      if (!want) { setAttrs(this.info, { "data-state": "empty" }); setText(this.info, "No stored encounter yet."); return; }
      this.select.value = want;
      await this.load(want, want === this.o.encounter ? this.o.t : null);
    } catch (err) { this.fail(err); }
  }

  /** Load an encounter's timeline and drawable events (paged), then show it at `t` (default: its end). */
  async load(name: string, t: number | null): Promise<void> {
    const token = ++this.loadToken;
    this.name = name;
    this.recording = emptyRecording();
    this.rec.reset();
    this.run = null;
    this.runner.stop();
    this.showWhatifMap(false);
    setAttrs(this.info, { "data-state": "loading" });
    setText(this.info, `Loading ${name}…`);
    try {
      await this.fetchMore(name, token);
      if (token !== this.loadToken) return;
      const t0 = this.tl?.t_min ?? 0;
      const t1 = this.tl?.t_max ?? t0;
      this.play.setRange(t0, t1);
      this.play.seek(t ?? t1);
      this.applyTimeline();
      setAttrs(this.info, { "data-state": "ready", "data-encounter": name });
      this.describe();
      this.dirty = true;
    } catch (err) { this.fail(err); }
  }

  private async fetchMore(name: string, token: number): Promise<void> {
    const tl = parseTimeline(await api.timeline(this.o.token, name));
    if (token !== this.loadToken) return;
    for (;;) {
      const page = await api.eventsPage(this.o.token, name, this.recording.nextSeq);
      if (token !== this.loadToken) return;
      if (page.events.length === 0) break;
      addEvents(this.recording, page.events);
      this.recording.nextSeq = Math.max(this.recording.nextSeq, page.next);
      if (this.recording.events >= MAX_EVENTS) break;
    }
    this.tl = tl;
    this.rec.setSnapshots(tl.snapshots);
  }

  /** New events and marks of a growing (live) encounter; the replay time stays where it is. */
  private async refresh(): Promise<void> {
    if (this.name === null) return;
    const atEnd = this.play.t >= this.play.t1;
    try {
      await this.fetchMore(this.name, this.loadToken);
      this.play.setRange(this.tl?.t_min ?? this.play.t0, this.tl?.t_max ?? this.play.t1);
      if (atEnd && !this.play.playing) this.play.seek(this.play.t1);
      this.applyTimeline();
      this.describe();
      this.dirty = true;
    } catch (err) { this.fail(err); }
  }

  private describe(): void {
    const tl = this.tl;
    const span = tl && tl.t_min !== null && tl.t_max !== null ? Math.round((tl.t_max - tl.t_min) / 60) : 0;
    setText(this.info, `${this.name} · ${span} min · ${tl?.snapshots.length ?? 0} snapshots · ${tl?.marks.length ?? 0} marks`);
  }

  private applyTimeline(): void {
    const sources: TimelineSource[] = [{ source: "recorded", marks: this.tl?.marks ?? [], beliefs: this.tl?.beliefs ?? [] }];
    if (this.run && this.run.status === "done") sources.push({ source: "whatif", marks: this.run.marks, beliefs: [] });
    this.scrubber.min = String(this.play.t0);
    this.scrubber.max = String(this.play.t1);
    this.timeline.set(this.play.t0, this.play.t1, sources);
  }

  seek(t: number): void {
    this.play.seek(t);
    this.dirty = true;
  }

  private toggle(): void {
    if (this.play.playing) this.play.pause(); else this.play.play();
    setAttrs(this.playBtn, { "data-playing": String(this.play.playing) });
    setText(this.playBtn, this.play.playing ? "Pause" : "Play");
  }

  private render(): void {
    this.dirty = false;
    const t = this.play.t;
    const nowMs = performance.now();
    if (this.name === null) return;
    const beliefs = this.rec.beliefsAt(t);
    this.rec.render(frameAt(this.recording, { encounter: this.name, t, beliefs, nowMs }), t);
    if (this.wmap && this.run?.status === "done") {
      this.wmap.render(frameAt(this.recording, { encounter: this.name, t, beliefs: this.wmap.beliefsAt(t),
        proposals: [], nowMs }), t);
    }
    this.scrubber.value = String(t);
    setAttrs(this.scrubber, { "data-t": String(t) });
    setAttrs(this.timeText, { "data-t": String(t) });
    setText(this.timeText, clockText(t));
    this.timeline.setTime(t);
    if (!this.play.playing) {
      setAttrs(this.playBtn, { "data-playing": "false" });
      setText(this.playBtn, "Play");
    }
    if (nowMs - this.lastUrlMs > 1000 || !this.play.playing) {
      this.lastUrlMs = nowMs;
      history.replaceState(null, "", replayHash(this.name, t));
    }
  }

  /** A group hovered on a map (or tapped): its timeline marks light up, and it is ringed on both maps. */
  private hover(belief: string | null): void {
    this.timeline.highlight(belief);
    this.ring(belief);
  }

  private ring(belief: string | null): void {
    this.rec.highlight(belief);
    this.wmap?.highlight(belief);
  }

  private showPanel(on: boolean): void {
    this.panel.el.hidden = !on;
    setAttrs(this.whatifBtn, { "aria-pressed": String(on) });
    requestAnimationFrame(() => this.invalidate());
  }

  private startWhatif(body: api.WhatIfBody): void {
    if (this.name === null) return;
    this.panel.setError(null);
    this.panel.setStatus("queued", "Starting…");
    this.runner.start(this.name, body);
  }

  private onRun(s: RunSummary): void {
    this.run = s;
    const pct = Math.round(s.progress * 100);
    const text = s.status === "done"
      ? `Done in ${s.wall_s.toFixed(1)} s: ${s.counts.snapshots} snapshots, ${s.counts.beliefs} groups, `
        + `${s.counts.proposals} proposals${s.truncated ? ` (${s.truncated})` : ""}`
      : s.status === "failed" ? s.error ?? "failed" : `${s.status === "queued" ? "Queued" : "Running"}… ${pct} %`;
    this.panel.setStatus(s.status, text, s.id);
    if (s.status !== "done") return;
    this.showWhatifMap(true);
    if (this.wmapRun !== s.id) this.wmap?.reset();
    this.wmapRun = s.id;
    this.wmap?.setSnapshots(s.snapshots);
    if (this.wmap) this.wmap.titleEl.textContent = whatIfTitle(s);
    this.applyTimeline();
    this.dirty = true;
  }

  private showWhatifMap(on: boolean): void {
    if (on && this.wmap === null) {
      this.wmap = new ReplayMap({ testid: "whatif-map", title: "What-if", initialBounds: INITIAL_BOUNDS,
        fetchAt: (t) => api.whatifBeliefsAt(this.o.token, this.name ?? "", this.run?.id ?? "", t),
        onHover: (b) => this.hover(b), onPick: (b) => this.hover(b), onLoaded: () => { this.dirty = true; } },
      this.maps);
      this.wmap.el.classList.add("is-whatif");
      this.wmap.view.map.on("moveend", () => this.sync(this.wmap, this.rec));
      requestAnimationFrame(() => { this.invalidate(); this.sync(this.rec, this.wmap); });
    } else if (!on && this.wmap !== null) {
      this.wmap.destroy();
      this.wmap = null;
      this.wmapRun = null;
      requestAnimationFrame(() => this.invalidate());
    }
    setAttrs(this.maps, { "data-whatif": String(this.wmap !== null) });
  }

  /** Keep the two maps on the same view. */
  private sync(from: ReplayMap | null, to: ReplayMap | null): void {
    if (this.syncing || from === null || to === null) return;
    this.syncing = true;
    to.view.map.setView(from.view.map.getCenter(), from.view.map.getZoom(), { animate: false });
    this.syncing = false;
  }
}
