/** Starts a what-if run (POST) and polls it until it is done or failed; hands every summary to `onSummary`. */
import { ApiError, getWhatif, startWhatif, type WhatIfBody } from "./api";
import { parseMarks, parseSnapshots, type Mark } from "./timeline_model";

const POLL_MS = 500;

export interface RunSummary {
  id: string;
  status: string;
  error: string | null;
  progress: number;
  truncated: string | null;
  wall_s: number;
  changed: Record<string, Record<string, unknown>>;
  planner: boolean;
  marks: Mark[];
  snapshots: [number, number][];
  counts: { snapshots: number; beliefs: number; proposals: number };
}

/** A run summary from the server (defensive). */
export function parseRun(v: unknown): RunSummary | null {
  if (typeof v !== "object" || v === null) return null;
  const o = v as Record<string, unknown>;
  if (typeof o.id !== "string" || typeof o.status !== "string") return null;
  const c = (typeof o.counts === "object" && o.counts !== null ? o.counts : {}) as Record<string, unknown>;
  const n = (x: unknown) => (typeof x === "number" && Number.isFinite(x) ? x : 0);
  return {
    id: o.id, status: o.status, error: typeof o.error === "string" ? o.error : null, progress: n(o.progress),
    truncated: typeof o.truncated === "string" ? o.truncated : null, wall_s: n(o.wall_s),
    changed: (typeof o.changed === "object" && o.changed !== null ? o.changed : {}) as RunSummary["changed"],
    planner: o.planner === true, marks: parseMarks(o.marks), snapshots: parseSnapshots(o.snapshots),
    counts: { snapshots: n(c.snapshots), beliefs: n(c.beliefs), proposals: n(c.proposals) },
  };
}

/** "What-if: estimator.delta_silent_s = 300" (or "same settings"). */
export function whatIfTitle(s: Pick<RunSummary, "changed" | "planner">): string {
  const parts = Object.entries(s.changed).flatMap(([sec, f]) => Object.entries(f).map(([k, v]) => `${sec}.${k} = ${String(v)}`));
  return `What-if: ${parts.length ? parts.join(", ") : "same settings"}${s.planner ? "" : " (no planner)"}`;
}

export class WhatIfRunner {
  private timer: ReturnType<typeof setTimeout> | null = null;
  private generation = 0;

  constructor(private readonly token: string, private readonly onSummary: (s: RunSummary) => void,
    private readonly onError: (message: string) => void) {}

  start(encounter: string, body: WhatIfBody): void {
    this.stop();
    const gen = ++this.generation;
    startWhatif(this.token, encounter, body).then((v) => this.handle(gen, encounter, v), (e) => this.fail(gen, e));
  }

  stop(): void {
    this.generation++;
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
  }

  private handle(gen: number, encounter: string, v: unknown): void {
    if (gen !== this.generation) return;
    const s = parseRun(v);
    if (s === null) { this.onError("The server answered without a what-if run."); return; }
    this.onSummary(s);
    if (s.status === "queued" || s.status === "running") {
      this.timer = setTimeout(() => {
        getWhatif(this.token, encounter, s.id).then((x) => this.handle(gen, encounter, x), (e) => this.fail(gen, e));
      }, POLL_MS);
    }
  }

  private fail(gen: number, err: unknown): void {
    if (gen !== this.generation) return;
    const status = err instanceof ApiError ? ` (${err.status})` : "";
    this.onError(`${(err as Error).message}${status}`);
  }
}
