/**
 * The replay timeline: one row for decisions (proposals, resolutions, commands, operator actions, advice), one per
 * whale group (its span and status changes), the same again for a what-if run; a cursor at the replay time.
 * Tap a mark (or the track within 22 px of one) -> seek to it and show what it was above the rows; tap the track
 * elsewhere -> seek there; hover a mark -> its group is ringed on the maps.
 * `highlight(id)` marks a group's row and marks (hovering the group on a map).
 */
import { h, setAttrs } from "../ui/dom";
import { type BeliefSpan, type Mark, nearestMark, rowOf, rows, tOf } from "./timeline_model";

const SNAP_PX = 22;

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

  constructor(private readonly o: TimelineOptions) {
    this.cursor = h("div", { class: "tl-cursor", "data-testid": "timeline-cursor", "aria-hidden": "true" });
    this.body = h("div", { class: "tl-body" });
    this.info = h("div", { class: "tl-info", "data-testid": "timeline-info", role: "status", hidden: true });
    this.el = h("div", { class: "replay-timeline", "data-testid": "replay-timeline", "data-highlight": "" },
      this.info, this.body);
  }

  /** Seek to a mark and say on screen what it was (on a tablet there is no hover to read its title). */
  private pick(m: Mark): void {
    const at = new Date(m.t * 1000).toISOString().slice(11, 19);
    this.info.textContent = `${at} UTC · ${m.label || m.kind}`;
    setAttrs(this.info, { "data-seq": String(m.seq) });
    this.info.hidden = false;
    this.o.onSeek(m.t);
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
      b.addEventListener("click", (e) => { e.stopPropagation(); this.pick(m); });
      b.addEventListener("mouseenter", () => this.o.onHoverBelief(m.belief));
      b.addEventListener("mouseleave", () => this.o.onHoverBelief(null));
      track.append(b);
    }
    // A tap on the row (the touch target: marks are too narrow for fingers) snaps to a mark within 22 px.
    track.addEventListener("click", (e) => {
      const r = track.getBoundingClientRect();
      const x = e.clientX - r.left;
      const near = nearestMark(src.marks, row, x, this.t0, this.t1, r.width, SNAP_PX);
      if (near !== null) this.pick(near);
      else this.o.onSeek(tOf(x, this.t0, this.t1, r.width));
    });
    return h("div", { class: "tl-row", "data-row": row, "data-source": src.source, "data-highlight": "false" },
      label, track);
  }

  setTime(t: number): void {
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
