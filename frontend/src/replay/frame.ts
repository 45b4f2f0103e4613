/**
 * The console state at a replay time t, rebuilt from a loaded recording (events) plus the belief snapshot in force
 * at t (fetched from the server's stored snapshots). Pure: no clocks, no I/O. Times are seconds (event time).
 * Windows match the live reducer's (DEFAULT_LIMITS): boat track 2 h, bearings 10 min, UAV track 2 h.
 */
import { isObj, num, parseBatchEvent, parseBoat } from "../state/parse";
import { initialState } from "../state/reducer";
import { uavView } from "../state/uav";
import type { AcousticBatch, BeliefSnapshot, BoatState, ConsoleState, LoggedEvent, TrackPoint } from "../state/types";
import { DEFAULT_LIMITS } from "../state/types";

type Obj = Record<string, unknown>;

export interface Recording {
  boat: BoatState[];
  boatTrack: TrackPoint[];
  batches: AcousticBatch[];
  /** uav_telemetry payloads with their time, and the airborne positions among them */
  uav: { t: number; p: Obj }[];
  uavTrack: TrackPoint[];
  proposals: { t: number; p: Obj }[];
  /** proposal id -> time it was resolved (approved, rejected, superseded...) */
  resolvedAt: Map<string, number>;
  /** seq to continue loading from */
  nextSeq: number;
  events: number;
}

export function emptyRecording(): Recording {
  return { boat: [], boatTrack: [], batches: [], uav: [], uavTrack: [], proposals: [], resolvedAt: new Map(),
    nextSeq: 0, events: 0 };
}

function byT<T>(list: T[], t: (x: T) => number): void {
  for (let i = 1; i < list.length; i++) {
    if (t(list[i]) < t(list[i - 1])) { list.sort((a, b) => t(a) - t(b)); return; }
  }
}

/** Add a page of logged events (any order within; the recording stays sorted by time). Mutates `rec`. */
export function addEvents(rec: Recording, events: LoggedEvent[]): Recording {
  for (const ev of events) {
    rec.nextSeq = Math.max(rec.nextSeq, ev.seq);
    rec.events++;
    const p = isObj(ev.payload) ? ev.payload : {};
    if (ev.type === "boat_fix") {
      const b = parseBoat({ ...p, t: num(p.t) ?? ev.t });
      if (b) { rec.boat.push(b); rec.boatTrack.push([b.t, b.lon, b.lat]); }
    } else if (ev.type === "acoustic_aoa_batch") {
      const b = parseBatchEvent(ev.seq, ev.t, p);
      if (b) rec.batches.push(b);
    } else if (ev.type === "uav_telemetry") {
      rec.uav.push({ t: ev.t, p });
      const v = uavView(p);
      if (v !== null && v.airborne && v.lat !== null && v.lon !== null) rec.uavTrack.push([ev.t, v.lon, v.lat]);
    } else if (ev.type === "proposal") {
      rec.proposals.push({ t: ev.t, p });
      if (typeof p.supersedes === "string" && !rec.resolvedAt.has(p.supersedes)) rec.resolvedAt.set(p.supersedes, ev.t);
    } else if (ev.type === "proposal_resolution" && typeof p.id === "string" && !rec.resolvedAt.has(p.id)) {
      rec.resolvedAt.set(p.id, ev.t);
    }
  }
  byT(rec.boat, (b) => b.t); byT(rec.boatTrack, (x) => x[0]); byT(rec.batches, (b) => b.t);
  byT(rec.uav, (x) => x.t); byT(rec.uavTrack, (x) => x[0]); byT(rec.proposals, (x) => x.t);
  return rec;
}

/** How many items have key <= t (binary search over a list sorted by key). */
export function countUpTo<T>(list: readonly T[], t: number, key: (x: T) => number): number {
  let lo = 0, hi = list.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (key(list[mid]) <= t) lo = mid + 1; else hi = mid;
  }
  return lo;
}

function windowed<T>(list: readonly T[], t: number, windowS: number, max: number, key: (x: T) => number): T[] {
  const end = countUpTo(list, t, key);
  const start = Math.max(countUpTo(list, t - windowS - 1e-9, key), end - max);
  return list.slice(Math.max(0, start), end);
}

/** The UAV telemetry merged as the live reducer would have it at t (the last few reports, newest wins). */
export function uavAt(rec: Recording, t: number, depth = 30): Obj | null {
  const end = countUpTo(rec.uav, t, (x) => x.t);
  if (end === 0) return null;
  const out: Obj = {};
  for (const { p } of rec.uav.slice(Math.max(0, end - depth), end)) {
    for (const [k, v] of Object.entries(p)) if (v !== null && v !== undefined) out[k] = v;
  }
  return out;
}

/** Proposals pending at t: made by t, not expired, resolved or superseded by t. */
export function proposalsAt(list: readonly { t: number; p: Obj }[], resolvedAt: ReadonlyMap<string, number>,
  t: number): Obj[] {
  const out: Obj[] = [];
  for (const { t: made, p } of list.slice(0, countUpTo(list, t, (x) => x.t))) {
    const exp = num(p.expires_t);
    const id = typeof p.id === "string" ? p.id : "";
    const gone = resolvedAt.get(id);
    if ((exp !== null && t >= exp) || (gone !== undefined && gone <= t) || made > t) continue;
    out.push(p);
  }
  return out;
}

export interface FrameInput {
  encounter: string;
  t: number;
  beliefs: BeliefSnapshot | null;
  /** proposals to draw instead of the recorded ones (a what-if run's) */
  proposals?: Obj[];
  /** client monotonic ms (the UAV layer judges telemetry silence on it: a replayed UAV is never "silent") */
  nowMs: number;
}

/** The state the live console would have held at t. */
export function frameAt(rec: Recording, f: FrameInput): ConsoleState {
  const L = DEFAULT_LIMITS;
  const boatIdx = countUpTo(rec.boat, f.t, (b) => b.t);
  const uav = uavAt(rec, f.t);
  const beliefs = f.beliefs !== null && f.beliefs.t <= f.t ? f.beliefs : null;
  return {
    ...initialState(),
    lastSeq: 0, serverSeq: 0, serverTime: f.t, receivedAtMs: f.nowMs, clockRate: 1,
    encounter: { name: f.encounter, started_t: rec.boat[0]?.t ?? null },
    boat: boatIdx > 0 ? rec.boat[boatIdx - 1] : null,
    boatTrack: windowed(rec.boatTrack, f.t, L.trackWindowS, L.maxTrackPoints, (x) => x[0]),
    acoustic: windowed(rec.batches, f.t, L.acousticWindowS, L.maxAcousticBatches, (b) => b.t),
    beliefs,
    uav,
    uavReceivedAtMs: uav === null ? null : f.nowMs,
    uavTrack: windowed(rec.uavTrack, f.t, L.uavTrackWindowS, L.maxUavTrackPoints, (x) => x[0]),
    proposals: f.proposals ?? proposalsAt(rec.proposals, rec.resolvedAt, f.t),
    snapshots: 1,
  };
}
