/**
 * The replay timeline: one row for decisions (proposals, resolutions, commands, operator actions, advice), one per
 * whale group (its span and status changes), the same again for a what-if run; a cursor at the replay time.
 * Tap a mark (or the track within 22 px of one) -> seek to it and show what it was above the rows; when the tap
 * reaches several marks drawn within CLUSTER_PX of each other, the line lists them to choose from; tap the track
 * elsewhere -> seek there; hover a mark -> its group is ringed on the maps. The line goes once playback has moved
 * away from the mark.
 * `highlight(id)` marks a group's row and marks (hovering the group on a map).
 */
import { h, setAttrs } from "../ui/dom";
import { type BeliefSpan, type Mark, marksNear, nearestMark, rowOf, rows, tOf, xOf } from "./timeline_model";

const SNAP_PX = 22;
/** marks this close (px) to the one tapped are offered as a choice: a fingertip cannot tell them apart */
const CLUSTER_PX = 12;
const MAX_CHOICES = 60;
/** the tapped mark's line goes when playback is this far (s, or 1 % of the span) from it */
const STALE_S = 60;

function clockText(t: number): string {
  return new Date(t * 1000).toISOString().slice(11, 19);
}

export interface TimelineSource {
  source: "recorded" | "whatif";
  marks: Mark[];
  beliefs: BeliefSpan[];
}

export interface TimelineOptions {
  onSeek: (t: number) => void;
  onHoverBelief: (belief: string | null) => void;
}

function pct(t: number, t0: number, t1: number): string {
  return `${(t1 > t0 ? Math.min(1, Math.max(0, (t - t0) / (t1 - t0))) * 100 : 0).toFixed(3)}%`;
}

export class TimelineView {
  readonly el: HTMLElement;
  private readonly body: HTMLElement;
  private readonly cursor: HTMLElement;
  /** what the last tapped mark was (its label: a proposal's action and reason, a command and its outcome...) */
  private readonly info: HTMLElement;
  private t0 = 0;
  private t1 = 1;
  private hl: string | null = null;
  private pickedT: number | null = null;

  constructor(private readonly o: TimelineOptions) {
    this.cursor = h("div", { class: "tl-cursor", "data-testid": "timeline-cursor", "aria-hidden": "true" });
    this.body = h("div", { class: "tl-body" });
    this.info = h("div", { class: "tl-info", "data-testid": "timeline-info", role: "status", hidden: true });
    this.el = h("div", { class: "replay-timeline", "data-testid": "replay-timeline", "data-highlight": "" },
      this.info, this.body);
  }

  /** Seek to a mark and say on screen what it was (on a tablet there is no hover to read its title). */
  private pick(m: Mark): void {
    this.info.textContent = `${clockText(m.t)} UTC · ${m.label || m.kind}`;
    setAttrs(this.info, { "data-seq": String(m.seq), "data-choices": "" });
    this.info.hidden = false;
    this.pickedT = m.t;
    this.o.onSeek(m.t);
  }

  /** A tap that reaches several marks (a flight's proposal, approval and commands sit within a few px of each
   * other on a long encounter): list them in the info line, one button each, instead of guessing. */
  private tapped(near: Mark[], elsewhere: () => number): void {
    if (near.length === 1) { this.pick(near[0]); return; }
    if (near.length === 0) { this.o.onSeek(elsewhere()); return; }
    const list = near.slice(0, MAX_CHOICES).sort((a, b) => a.t - b.t || a.seq - b.seq).map((m) => {
      const b = h("button", { type: "button", class: "tl-choice", "data-testid": "timeline-choice",
        "data-seq": String(m.seq), "data-kind": m.kind, title: m.label }, `${clockText(m.t)} · ${m.label || m.kind}`);
      b.addEventListener("click", (e) => { e.stopPropagation(); this.pick(m); });
      return b;
    });
    const more = near.length > MAX_CHOICES ? [h("span", { class: "muted" }, `(the ${MAX_CHOICES} nearest)`)] : [];
    this.info.replaceChildren(h("span", {}, `${near.length} marks here, tap one:`), ...more,
      h("div", { class: "tl-choices" }, ...list));
    setAttrs(this.info, { "data-seq": "", "data-choices": String(near.length) });
    this.info.hidden = false;
    this.pickedT = near[0].t;
  }

  set(t0: number, t1: number, sources: TimelineSource[]): void {
    this.t0 = t0;
    this.t1 = Math.max(t1, t0 + 1);
    this.body.replaceChildren();
    for (const src of sources) {
      for (const row of rows(src.marks, src.beliefs)) this.body.append(this.row(src, row));
    }
    this.body.append(this.cursor);
    this.applyHighlight();
  }

  private row(src: TimelineSource, row: string): HTMLElement {
    const prefix = src.source === "whatif" ? "what-if · " : "";
    const label = h("div", { class: "tl-label", title: row }, prefix + (row === "decisions" ? "Decisions" : row));
    const track = h("div", { class: "tl-track" });
    const span = src.beliefs.find((b) => b.id === row);
    if (span) {
      const end = span.retired_t ?? Math.max(span.last_t, this.t1);
      track.append(h("div", { class: "tl-span", style: `left:${pct(span.first_t, this.t0, this.t1)};`
        + `right:${(100 - parseFloat(pct(end, this.t0, this.t1))).toFixed(3)}%` }));
    }
    for (const m of src.marks) {
      if (rowOf(m) !== row) continue;
      const b = h("button", { type: "button", class: `tl-mark kind-${m.kind}`, "data-testid": "timeline-mark",
        "data-t": String(m.t), "data-seq": String(m.seq), "data-kind": m.kind, "data-belief": m.belief ?? "",
        "data-source": src.source, "data-highlight": "false", title: m.label, "aria-label": m.label,
        style: `left:${pct(m.t, this.t0, this.t1)}` });
      b.addEventListener("click", (e) => {
        e.stopPropagation();
        const w = track.getBoundingClientRect().width;
        this.tapped(marksNear(src.marks, row, xOf(m.t, this.t0, this.t1, w), this.t0, this.t1, w, CLUSTER_PX), () => m.t);
      });
      b.addEventListener("mouseenter", () => this.o.onHoverBelief(m.belief));
      b.addEventListener("mouseleave", () => this.o.onHoverBelief(null));
      track.append(b);
    }
    // A tap on the row (the touch target: marks are too narrow for fingers) snaps to a mark within 22 px.
    track.addEventListener("click", (e) => {
      const r = track.getBoundingClientRect();
      const x = e.clientX - r.left;
      const nearest = nearestMark(src.marks, row, x, this.t0, this.t1, r.width, SNAP_PX);
      const near = nearest === null ? [] : marksNear(src.marks, row, xOf(nearest.t, this.t0, this.t1, r.width),
        this.t0, this.t1, r.width, CLUSTER_PX);
      this.tapped(near, () => tOf(x, this.t0, this.t1, r.width));
    });
    return h("div", { class: "tl-row", "data-row": row, "data-source": src.source, "data-highlight": "false" },
      label, track);
  }

  setTime(t: number): void {
    // the line speaks of the tapped mark: once playback has moved well away from it, it goes
    if (this.pickedT !== null && Math.abs(t - this.pickedT) > Math.max(STALE_S, (this.t1 - this.t0) * 0.01)) {
      this.info.hidden = true;
      this.pickedT = null;
    }
    this.cursor.style.left = `calc(var(--tl-label) + (100% - var(--tl-label)) * ${
      parseFloat(pct(t, this.t0, this.t1)) / 100})`;
  }

  /** Highlight a group's row and marks (null clears). */
  highlight(belief: string | null): void {
    if (belief === this.hl) return;
    this.hl = belief;
    this.applyHighlight();
  }

  private applyHighlight(): void {
    setAttrs(this.el, { "data-highlight": this.hl ?? "" });
    for (const el of this.body.querySelectorAll<HTMLElement>("[data-highlight]")) {
      const id = el.classList.contains("tl-row") ? el.dataset.row : el.dataset.belief;
      setAttrs(el, { "data-highlight": String(this.hl !== null && id === this.hl) });
    }
  }
}
