/**
 * The reducer's UAV, command, mode and proposal parts (pure; `nowMs` is the client's monotonic clock in ms,
 * server times are seconds). Called from reducer.ts for snapshots, events and local actions.
 */
import { wrapLon } from "../geo/geodesy";
import { parseCommand } from "./commands";
import { isObj, num } from "./parse";
import { proposalId } from "./proposals";
import type {
  CommandRecord, ConsoleState, DecisionKind, DecisionMode, Limits, ResolvedProposal, TrackPoint,
} from "./types";
import { DECISION_KINDS } from "./types";
import { uavView } from "./uav";

type Obj = Record<string, unknown>;

const MODES = new Set<string>(["manual", "approve", "autonomous"]);
/** a new UAV track point once it moved this far (m) or this long passed (s) */
const TRACK_MIN_MOVE_M = 2;
const TRACK_MIN_DT_S = 5;

export function parseModes(v: unknown, base: Record<DecisionKind, DecisionMode> | null = null):
  Record<DecisionKind, DecisionMode> | null {
  if (!isObj(v)) return base;
  const out = { ...(base ?? { takeoff: "approve", target: "approve", return: "approve" }) };
  let any = false;
  for (const k of DECISION_KINDS) {
    const m = v[k];
    if (typeof m === "string" && MODES.has(m)) { out[k] = m as DecisionMode; any = true; }
  }
  return any ? out : base;
}

function pruneUavTrack(track: TrackPoint[], limits: Limits): TrackPoint[] {
  if (track.length === 0) return track;
  const newest = track[track.length - 1][0];
  let start = 0;
  while (start < track.length && track[start][0] < newest - limits.uavTrackWindowS) start++;
  start = Math.max(start, track.length - limits.maxUavTrackPoints);
  return start > 0 ? track.slice(start) : track;
}

/** Merge a telemetry payload; extend the track while airborne. */
export function applyTelemetry(state: ConsoleState, t: number, p: Obj, nowMs: number, limits: Limits): ConsoleState {
  const known = Object.fromEntries(Object.entries(p).filter(([, v]) => v !== null && v !== undefined));
  const uav = { ...(state.uav ?? {}), ...known };
  const v = uavView(uav);
  let track = state.uavTrack;
  if (v !== null && v.airborne && v.lat !== null && v.lon !== null) {
    const tt = num(p.t) ?? t;
    const last = track[track.length - 1];
    const movedM = last === undefined ? Infinity
      : Math.hypot((v.lat - last[2]) * 111_320, wrapLon(v.lon - last[1]) * 111_320 * Math.cos((v.lat * Math.PI) / 180));
    if (last === undefined || (tt >= last[0] && (movedM >= TRACK_MIN_MOVE_M || tt - last[0] >= TRACK_MIN_DT_S))) {
      track = pruneUavTrack([...track, [tt, v.lon, v.lat]], limits);
    }
  }
  const safetyReturn = p.landed === "on_ground" ? null : state.safetyReturn;  // the server's view clears it so
  return { ...state, uav, uavTrack: track, uavReceivedAtMs: nowMs, safetyReturn };
}

/** Flight commands only: the home following the boat (`set_home`, a few a minute) would crowd them out of the
 * bounded list, and no view shows it. */
function flightCommand(p: unknown): CommandRecord | null {
  const rec = parseCommand(p);
  return rec === null || rec.kind === "set_home" ? null : rec;
}

export function applyCommand(state: ConsoleState, p: Obj, limits: Limits): ConsoleState {
  const rec = flightCommand(p);
  if (rec === null) return state;
  const commands = [...state.commands, rec];
  return { ...state, commands: commands.length > limits.maxCommands ? commands.slice(-limits.maxCommands) : commands };
}

export function parseCommands(v: unknown, limits: Limits): CommandRecord[] {
  const all = (Array.isArray(v) ? v : []).map(flightCommand).filter((c): c is CommandRecord => c !== null);
  return all.length > limits.maxCommands ? all.slice(-limits.maxCommands) : all;
}

/** set_mode, autonomy_suspended, autonomy_resumed, safety_return (the same folding as the server's live view). */
export function applyOperatorAction(state: ConsoleState, t: number, p: Obj): ConsoleState {
  const detail = isObj(p.detail) ? p.detail : {};
  switch (p.action) {
    case "set_mode": {
      if (typeof detail.kind !== "string") return state;
      const modes = parseModes({ [detail.kind]: detail.mode }, state.modes);
      return modes === state.modes ? state : { ...state, modes };
    }
    case "autonomy_suspended":
      return { ...state, autonomySuspended: { t, ...detail } };
    case "autonomy_resumed":
      return state.autonomySuspended === null ? state : { ...state, autonomySuspended: null };
    case "safety_return":
      return { ...state, safetyReturn: { t, ...detail } };
    default:
      return state;
  }
}

function resolvedEntry(p: Obj, status: string, by: string | null, nowMs: number, note: string | null = null):
  ResolvedProposal {
  return { id: proposalId(p) ?? "?", kind: String(p.kind ?? "?"), action: String(p.action ?? p.kind ?? "?"), status,
    by, atMs: nowMs, note };
}

function addResolved(list: ResolvedProposal[], r: ResolvedProposal): ResolvedProposal[] {
  return [...list.filter((x) => x.id !== r.id), r].slice(-10);
}

/** A `proposal` event: pending ones join the queue (replacing the same id); `supersedes` retires the older one. */
export function applyProposal(state: ConsoleState, p: Obj, nowMs: number): ConsoleState {
  const id = proposalId(p);
  const sup = typeof p.supersedes === "string" ? p.supersedes : null;
  const old = sup === null ? undefined : state.proposals.find((q) => proposalId(q) === sup);
  let resolved = state.resolved;
  if (old !== undefined) resolved = addResolved(resolved, resolvedEntry(old, "superseded", id, nowMs));
  const others = state.proposals.filter((q) => (id === null || proposalId(q) !== id) && q !== old);
  const pending = p.status === undefined || p.status === "pending";
  return { ...state, proposals: pending ? [...others, p] : others, resolved };
}

/** A `proposal_resolution` event ({id, status, resolved_by}); unknown ids change nothing. */
export function applyResolution(state: ConsoleState, p: Obj, nowMs: number): ConsoleState {
  const old = state.proposals.find((q) => proposalId(q) === p.id);
  if (old === undefined) return state;
  const status = typeof p.status === "string" ? p.status : "resolved";
  const by = typeof p.resolved_by === "string" ? p.resolved_by : typeof p.by === "string" ? p.by : null;
  const note = typeof p.note === "string" ? p.note : null;
  return { ...state, proposals: state.proposals.filter((q) => q !== old),
    resolved: addResolved(state.resolved, resolvedEntry(old, status, by, nowMs, note)) };
}

/** A REST answer says a proposal is no longer pending (409): drop it with that status. */
export function proposalGone(state: ConsoleState, id: string, status: string, by: string | null,
  nowMs: number): ConsoleState {
  const old = state.proposals.find((q) => proposalId(q) === id);
  if (old === undefined) return state;
  return { ...state, proposals: state.proposals.filter((q) => q !== old),
    resolved: addResolved(state.resolved, resolvedEntry(old, status, by, nowMs)) };
}

function expired(p: Obj, serverTime: number): boolean {
  const e = num(p.expires_t);
  return e !== null && serverTime >= e;
}

/** Move proposals whose expires_t the server clock has passed out of the queue (flashed as "expired"). */
export function expireProposals(state: ConsoleState, serverTime: number | null, nowMs: number): ConsoleState {
  if (serverTime === null || !state.proposals.some((p) => expired(p, serverTime))) return state;
  let resolved = state.resolved;
  for (const p of state.proposals) if (expired(p, serverTime)) resolved = addResolved(resolved, resolvedEntry(p, "expired", null, nowMs));
  return { ...state, proposals: state.proposals.filter((p) => !expired(p, serverTime)), resolved };
}

/** Pending proposals of a snapshot, minus those already expired by its server_time (the server keeps them). */
export function snapshotProposals(v: unknown, serverTime: number): Obj[] {
  return (Array.isArray(v) ? v : []).filter(isObj)
    .filter((p) => (p.status === undefined || p.status === "pending") && !expired(p, serverTime));
}

export function pruneResolved(state: ConsoleState, nowMs: number, limits: Limits): ConsoleState {
  if (!state.resolved.some((r) => nowMs - r.atMs > limits.resolvedKeepMs)) return state;
  return { ...state, resolved: state.resolved.filter((r) => nowMs - r.atMs <= limits.resolvedKeepMs) };
}

/**
 * Server time, its client receipt time and the clock-rate estimate: server seconds elapsed per client second,
 * measured over >= 2 s of client time and smoothed (1 live; 10 in a 10x demo replay).
 */
export function withClock(state: ConsoleState, serverTime: number | null, nowMs: number): ConsoleState {
  if (serverTime === null) return { ...state, receivedAtMs: nowMs };
  let { clockRate, rateAnchor } = state;
  if (rateAnchor === null || serverTime < rateAnchor[0] || nowMs < rateAnchor[1]) {
    rateAnchor = [serverTime, nowMs];
  } else if (nowMs - rateAnchor[1] >= 2000) {
    const measured = (serverTime - rateAnchor[0]) / ((nowMs - rateAnchor[1]) / 1000);
    if (Number.isFinite(measured) && measured > 0) {
      const m = Math.min(1000, Math.max(0.01, measured));
      clockRate = Math.abs(m - 1) < 0.05 ? 1 : (clockRate === 1 ? m : 0.5 * clockRate + 0.5 * m);
    }
    rateAnchor = [serverTime, nowMs];
  }
  return { ...state, serverTime, receivedAtMs: nowMs, clockRate, rateAnchor };
}
