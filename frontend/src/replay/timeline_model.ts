/**
 * Timeline data for replay: marks (status changes, decisions, commands) as the server's timeline route gives
 * them, rows (one for decisions, one per whale group), time <-> x, and lookups. Pure.
 */

export interface Mark {
  t: number;
  seq: number;
  kind: string;
  belief: string | null;
  label: string;
}

export interface BeliefSpan {
  id: string;
  first_t: number;
  last_t: number;
  status: string | null;
  retired_t: number | null;
}

export interface Timeline {
  encounter: string;
  t_min: number | null;
  t_max: number | null;
  marks: Mark[];
  beliefs: BeliefSpan[];
  /** [t, seq] of every belief snapshot, oldest first */
  snapshots: [number, number][];
}

function isObj(v: unknown): v is Record<string, unknown> {
  return typeof v === "object" && v !== null && !Array.isArray(v);
}

function fin(v: unknown): number | null {
  return typeof v === "number" && Number.isFinite(v) ? v : null;
}

export function parseMarks(v: unknown): Mark[] {
  if (!Array.isArray(v)) return [];
  const out: Mark[] = [];
  for (const m of v) {
    if (!isObj(m) || fin(m.t) === null) continue;
    out.push({ t: m.t as number, seq: fin(m.seq) ?? 0, kind: typeof m.kind === "string" ? m.kind : "other",
      belief: typeof m.belief === "string" ? m.belief : null, label: typeof m.label === "string" ? m.label : "" });
  }
  return out.sort((a, b) => a.t - b.t || a.seq - b.seq);
}

export function parseSnapshots(v: unknown): [number, number][] {
  if (!Array.isArray(v)) return [];
  return v.filter((x): x is [number, number] => Array.isArray(x) && fin(x[0]) !== null && fin(x[1]) !== null)
    .map((x) => [x[0], x[1]] as [number, number]);
}

/** A timeline document from GET /api/v1/encounters/{name}/timeline (defensive). */
export function parseTimeline(v: unknown): Timeline {
  const o = isObj(v) ? v : {};
  const beliefs = (Array.isArray(o.beliefs) ? o.beliefs : []).filter(isObj).filter((b) => typeof b.id === "string")
    .map((b) => ({ id: b.id as string, first_t: fin(b.first_t) ?? 0, last_t: fin(b.last_t) ?? 0,
      status: typeof b.status === "string" ? b.status : null, retired_t: fin(b.retired_t) }));
  return { encounter: typeof o.encounter === "string" ? o.encounter : "", t_min: fin(o.t_min), t_max: fin(o.t_max),
    marks: parseMarks(o.marks), beliefs, snapshots: parseSnapshots(o.snapshots) };
}

/** The snapshot in force at t ([t, seq] of the latest at or before t), or null before the first. */
export function snapshotAt(snaps: readonly [number, number][], t: number): [number, number] | null {
  let lo = 0, hi = snaps.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (snaps[mid][0] <= t) lo = mid + 1; else hi = mid;
  }
  return lo === 0 ? null : snaps[lo - 1];
}

/** Rows: "decisions" first, then one per belief id in order of first appearance. */
export function rows(marks: readonly Mark[], beliefs: readonly BeliefSpan[]): string[] {
  const ids: string[] = [];
  for (const b of [...beliefs].sort((a, b) => a.first_t - b.first_t)) if (!ids.includes(b.id)) ids.push(b.id);
  for (const m of marks) if (m.belief !== null && m.kind === "status" && !ids.includes(m.belief)) ids.push(m.belief);
  return ["decisions", ...ids];
}

export function rowOf(m: Mark): string {
  return m.kind === "status" && m.belief !== null ? m.belief : "decisions";
}

export function xOf(t: number, t0: number, t1: number, width: number): number {
  return t1 > t0 ? ((t - t0) / (t1 - t0)) * width : 0;
}

export function tOf(x: number, t0: number, t1: number, width: number): number {
  return width > 0 ? t0 + (Math.min(width, Math.max(0, x)) / width) * (t1 - t0) : t0;
}

/** The mark nearest to x (within tolPx) in one row, or null. */
export function nearestMark(marks: readonly Mark[], row: string | null, x: number, t0: number, t1: number,
  width: number, tolPx: number): Mark | null {
  let best: Mark | null = null;
  let bestD = tolPx;
  for (const m of marks) {
    if (row !== null && rowOf(m) !== row) continue;
    const d = Math.abs(xOf(m.t, t0, t1, width) - x);
    if (d <= bestD) { best = m; bestD = d; }
  }
  return best;
}

/** Every mark within tolPx of x in one row, nearest first (a tap among marks drawn a few px apart). */
export function marksNear(marks: readonly Mark[], row: string | null, x: number, t0: number, t1: number,
  width: number, tolPx: number): Mark[] {
  const near = marks.filter((m) => (row === null || rowOf(m) === row) && Math.abs(xOf(m.t, t0, t1, width) - x) <= tolPx);
  return near.sort((a, b) => Math.abs(xOf(a.t, t0, t1, width) - x) - Math.abs(xOf(b.t, t0, t1, width) - x)
    || a.t - b.t || a.seq - b.seq);
}

/** Marks that mention a belief (its status changes, proposals and advice about it). */
export function marksOf(marks: readonly Mark[], belief: string): Mark[] {
  return marks.filter((m) => m.belief === belief);
}
