/**
 * Dive clocks: per group, time since its last fluke-up / start of clicking (diving) or since its clicks stopped
 * (silent, surfaced), and where `now` (server clock, s) stands against the dive model's next surfacing window
 * (server app/dive_clock.py; absolute times, quantiles 5/50/95 %). Pure: the panel (ui/dive_clock.ts) renders these.
 */
import { isObj, num } from "./parse";
import type { DiveClock } from "./types";

/** closed: diving, window not open yet (before the dive's 5 % time); open: inside the window; overdue: past the
 * dive's 95 % time;
 * surface: silent or surfaced (the window is now, until the group dives again; only `surfaced` alerts). */
export type WindowState = "closed" | "open" | "overdue" | "surface";

export interface DiveClockView {
  id: string;
  status: string;
  state: WindowState;
  /** seconds since `since_t` */
  sinceS: number;
  /** "since clicks began" ... */
  sinceLabel: string;
  /** diving: seconds until the window opens (0 once open); surface: null */
  opensInS: number | null;
  /** seconds from now of the 5 / 50 / 95 % surfacing time (diving) or of the end of the surface stay (surface),
   * clamped at 0 */
  rangeS: [number, number, number];
  /** one line for the operator */
  text: string;
  /** the window is open, or the estimator says the group surfaced (not merely silent): the panel alerts */
  alert: boolean;
  /** the snapshot it came from is older than the limit */
  stale: boolean;
}

const SINCE: Record<string, string> = {
  clicks_began: "since clicks began", clicks_stopped: "since clicks stopped", seen_diving: "since seen diving",
};

function triple(v: unknown): [number, number, number] | null {
  if (!Array.isArray(v) || v.length < 3) return null;
  const a = num(v[0]), b = num(v[1]), c = num(v[2]);
  return a === null || b === null || c === null ? null : [a, b, c];
}

export function parseDiveClock(v: unknown): DiveClock | null {
  if (!isObj(v) || typeof v.id !== "string") return null;
  const since = num(v.since_t), t = num(v.t), opens = num(v.opens_t), start = triple(v.start_t), end = triple(v.end_t);
  if (since === null || t === null || opens === null || start === null || end === null) return null;
  const overdue = num(v.overdue_t) ?? start[2];
  const phase = v.phase === "surface" ? "surface" : "dive";
  return { id: v.id, status: typeof v.status === "string" ? v.status : "unknown", phase,
    basis: typeof v.basis === "string" ? v.basis : "", since_t: since, t, at_surface: v.at_surface === true || phase === "surface",
    opens_t: opens, overdue_t: overdue, start_t: start, end_t: end, p_surface: odds(v.p_surface) };
}

function odds(v: unknown): number | null {
  const p = num(v);
  return p === null ? null : Math.min(1, Math.max(0, p));
}

/** A list of dive clocks; anything malformed is dropped. Not a list: null (keep what we had). */
export function parseDiveClocks(v: unknown): DiveClock[] | null {
  if (!Array.isArray(v)) return null;
  return v.map(parseDiveClock).filter((c): c is DiveClock => c !== null);
}

/** "4:05", "1:02:09" (h:mm:ss from one hour) */
export function formatClock(s: number): string {
  const x = Math.max(0, Math.floor(s));
  const hh = Math.floor(x / 3600), mm = Math.floor((x % 3600) / 60), ss = x % 60;
  const two = (n: number) => String(n).padStart(2, "0");
  return hh > 0 ? `${hh}:${two(mm)}:${two(ss)}` : `${mm}:${two(ss)}`;
}

/** Whole minutes, at least 1 unless 0: "0 min", "1 min", "23 min" */
export function formatMin(s: number): string {
  return `${s <= 0 ? 0 : Math.max(1, Math.round(s / 60))} min`;
}

export function diveClockView(c: DiveClock, now: number, staleAfterS = 60): DiveClockView {
  const sinceS = Math.max(0, now - c.since_t);
  const rel = (t: number) => Math.max(0, t - now);
  const stale = now - c.t > staleAfterS;
  const base = { id: c.id, status: c.status, sinceS, sinceLabel: SINCE[c.basis] ?? "since status change", stale };
  if (c.at_surface) {
    const r: [number, number, number] = [rel(c.end_t[0]), rel(c.end_t[1]), rel(c.end_t[2])];
    const stay = r[2] <= 0 ? "surface stay longer than the model expects: may dive any moment"
      : `dives again in ~${formatMin(r[1])} (${formatMin(r[0])}–${formatMin(r[2])})`;
    // a silent group with the estimator's odds: how likely the silence is a surfacing rather than a pause
    const text = c.status === "silent" && c.p_surface !== null
      ? `silent: ${Math.round(100 * c.p_surface)} % likely at the surface, else a pause in its dive; if up, ${stay}`
      : r[2] <= 0 ? stay : `likely at the surface; ${stay}`;
    // silent may be a pause in clicking: only a surfacing the estimator believes (surfaced) alerts
    return { ...base, state: "surface", opensInS: null, rangeS: r, text, alert: c.status === "surfaced" };
  }
  const r: [number, number, number] = [rel(c.start_t[0]), rel(c.start_t[1]), rel(c.start_t[2])];
  if (now < c.opens_t) {
    return { ...base, state: "closed", opensInS: c.opens_t - now, rangeS: r, alert: false,
      text: `window opens in ${formatMin(c.opens_t - now)}; surfaces likely in ${formatMin(r[0])}–${formatMin(r[2])}`
        + ` (median ${formatMin(r[1])})` };
  }
  if (now < c.overdue_t) {
    return { ...base, state: "open", opensInS: 0, rangeS: r, alert: true,
      text: `surfacing window OPEN: likely within ${formatMin(r[2])} (median ${formatMin(r[1])})` };
  }
  return { ...base, state: "overdue", opensInS: 0, rangeS: r, alert: true,
    text: "overdue: longer than 95 % of modelled dives; surfacing any moment" };
}

/** The views of every clock, window-open ones first, then by how soon the window opens. */
export function diveClockViews(clocks: readonly DiveClock[], now: number | null, staleAfterS = 60): DiveClockView[] {
  if (now === null) return [];
  const order: Record<WindowState, number> = { overdue: 0, open: 1, surface: 2, closed: 3 };
  return clocks.map((c) => diveClockView(c, now, staleAfterS))
    .sort((a, b) => order[a.state] - order[b.state] || (a.opensInS ?? 0) - (b.opensInS ?? 0) || a.id.localeCompare(b.id));
}

/** Groups that started alerting since `prev` (group id -> was alerting when last seen); groups seen for the first
 * time do not (a tablet joining late is not told old news as if it were new). */
export function newlyOpened(prev: ReadonlyMap<string, boolean>, views: readonly DiveClockView[]): string[] {
  return views.filter((v) => v.alert && prev.get(v.id) === false).map((v) => v.id);
}
