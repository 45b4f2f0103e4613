/**
 * The console reducer: (state, message) -> new state, pure (no clocks, no I/O).
 * `nowMs` (client monotonic ms) is passed in so "server now" can be estimated later.
 * Applies websocket snapshots, events and heartbeats (docs/protocol.md) and local actions.
 */
import {
  isObj, num, parseBatchEvent, parseBeliefs, parseBoat, parseEncounter, parseHealth, parseSnapshotBatch, parseTrack,
} from "./parse";
import {
  applyCommand, applyOperatorAction, applyProposal, applyResolution, applyTelemetry, expireProposals, parseCommands,
  parseModes, proposalGone, pruneResolved, snapshotProposals, withClock,
} from "./reduce_uav";
import { holdClusters } from "./cluster_fans";
import { parseDiveClocks } from "./dive_clock";
import { parseArea } from "./operating_area";
import type {
  AcousticBatch, ConsoleState, EventMessage, Limits, LocalAction, LoggedEvent, ServerMessage, SnapshotMessage,
  TrackPoint,
} from "./types";
import { DEFAULT_LIMITS } from "./types";

export function initialState(): ConsoleState {
  return {
    lastSeq: -1, serverTime: null, receivedAtMs: null, serverSeq: -1, encounter: null, boatTrack: [], boat: null,
    acoustic: [], beliefs: null, diveClocks: [], area: null, autoReturn: true, safetyReturn: null, uav: null, uavReceivedAtMs: null, uavTrack: [],
    commands: [], modes: null,
    autonomySuspended: null, proposals: [], resolved: [], advice: null, health: null, snapshots: 0,
    eventsApplied: 0, gaps: 0, needsResync: false, clockRate: 1, rateAnchor: null,
  };
}

/** Keep the track within the time window (relative to its newest point) and under the point cap. */
export function pruneTrack(track: TrackPoint[], limits: Limits): TrackPoint[] {
  if (track.length === 0) return track;
  const newest = track[track.length - 1][0];
  let start = 0;
  while (start < track.length && track[start][0] < newest - limits.trackWindowS) start++;
  start = Math.max(start, track.length - limits.maxTrackPoints);
  return start > 0 ? track.slice(start) : track;
}

/** Keep acoustic batches within the window (relative to the newest batch) and under the count cap. */
export function pruneAcoustic(batches: AcousticBatch[], limits: Limits): AcousticBatch[] {
  if (batches.length === 0) return batches;
  const newest = batches.reduce((m, b) => Math.max(m, b.t), -Infinity);
  const kept = batches.filter((b) => b.t >= newest - limits.acousticWindowS);
  return kept.length > limits.maxAcousticBatches ? kept.slice(kept.length - limits.maxAcousticBatches) : kept;
}

function applySnapshot(state: ConsoleState, msg: SnapshotMessage, nowMs: number, limits: Limits): ConsoleState {
  const s = isObj(msg.state) ? msg.state : {};
  const acoustic = (Array.isArray(s.acoustic) ? s.acoustic : [])
    .map(parseSnapshotBatch).filter((b): b is AcousticBatch => b !== null).sort((a, b) => a.t - b.t);
  const boatTrack = parseTrack(s.boat_track).sort((a, b) => a[0] - b[0]);
  const encounter = parseEncounter(s.encounter);
  const sameEncounter = encounter !== null && encounter.name === state.encounter?.name;
  const clock = withClock(state, num(msg.server_time), nowMs);
  const uav = isObj(s.uav) ? s.uav : null;
  return {
    ...initialState(),
    lastSeq: msg.seq, serverSeq: Math.max(state.serverSeq, msg.seq), serverTime: msg.server_time, receivedAtMs: nowMs,
    clockRate: clock.clockRate, rateAnchor: clock.rateAnchor,
    encounter,
    boatTrack: pruneTrack(boatTrack, limits),
    boat: parseBoat(s.boat),
    acoustic: pruneAcoustic(acoustic, limits),
    beliefs: parseBeliefs(s.beliefs),
    diveClocks: parseDiveClocks(s.dive_clocks) ?? [],
    area: parseArea(s.safety),
    autoReturn: !(isObj(s.safety) && s.safety.auto_return === false),
    uav,
    uavReceivedAtMs: uav === null ? null : nowMs,
    // The server keeps no UAV track: the one drawn since connecting survives a resync of the same encounter.
    uavTrack: sameEncounter ? state.uavTrack : [],
    commands: parseCommands(s.commands, limits),
    modes: parseModes(s.modes),
    autonomySuspended: isObj(s.autonomy_suspended) ? s.autonomy_suspended : null,
    safetyReturn: isObj(s.safety_return) ? s.safety_return : null,
    proposals: snapshotProposals(s.proposals, num(msg.server_time) ?? -Infinity),
    resolved: sameEncounter ? state.resolved : [],
    advice: isObj(s.advice) ? s.advice : null,
    health: parseHealth(s.health),
    snapshots: state.snapshots + 1, eventsApplied: state.eventsApplied, gaps: state.gaps,
  };
}

/** Housekeeping on every server message: expire proposals by the server clock, forget old flashes. */
function tidy(state: ConsoleState, nowMs: number, limits: Limits): ConsoleState {
  return pruneResolved(expireProposals(state, state.serverTime, nowMs), nowMs, limits);
}

/** Apply one logged event's content. Unknown types change nothing. */
export function applyEventContent(state: ConsoleState, ev: LoggedEvent, limits: Limits, nowMs = 0): ConsoleState {
  const p = isObj(ev.payload) ? ev.payload : {};
  switch (ev.type) {
    case "boat_fix": {
      const boat = parseBoat({ ...p, t: num(p.t) ?? ev.t });
      if (boat === null) return state;
      const last = state.boatTrack[state.boatTrack.length - 1];
      const track = last !== undefined && boat.t < last[0]
        ? [...state.boatTrack, [boat.t, boat.lon, boat.lat] as TrackPoint].sort((a, b) => a[0] - b[0])
        : [...state.boatTrack, [boat.t, boat.lon, boat.lat] as TrackPoint];
      const newer = state.boat === null || boat.t >= state.boat.t;
      return { ...state, boat: newer ? boat : state.boat, boatTrack: pruneTrack(track, limits) };
    }
    case "acoustic_aoa_batch": {
      const batch = parseBatchEvent(ev.seq, ev.t, p);
      if (batch === null) return state;
      return { ...state, acoustic: pruneAcoustic([...state.acoustic, batch], limits) };
    }
    case "belief_snapshot": {
      const beliefs = parseBeliefs(p);
      return beliefs === null ? state : { ...state, beliefs: holdClusters(beliefs, state.beliefs) };
    }
    case "uav_telemetry":
      return applyTelemetry(state, ev.t, p, nowMs, limits);
    case "uav_command":
      return applyCommand(state, p, limits);
    case "operator_action":
      return applyOperatorAction(state, ev.t, p);
    case "proposal":
      return applyProposal(state, p, nowMs);
    case "proposal_resolution":
      return applyResolution(state, p, nowMs);
    case "maneuver_advice":
      return { ...state, advice: p };
    case "decision": {
      // A planner/estimator output wrapped as {kind, payload} (contracts/events.py Decision).
      const inner = isObj(p.payload) ? p.payload : {};
      const kind = typeof p.kind === "string" ? p.kind : "";
      if (kind === "decision") return state;
      return applyEventContent(state, { ...ev, type: kind, payload: inner }, limits, nowMs);
    }
    default:
      return state;
  }
}

function applyEvent(state: ConsoleState, msg: EventMessage, nowMs: number, limits: Limits): ConsoleState {
  const ev = msg.event;
  // Order, gaps and overlap go by the hub's publication seq (the one snapshots and since_seq use), not the log seq:
  // an input logged while the dispatcher is busy is published after the emissions of the one before it.
  const seq = num(msg.seq) ?? num(ev?.seq);
  const timed = tidy(withClock(state, num(msg.server_time) ?? state.serverTime, nowMs), nowMs, limits);
  if (seq === null || !isObj(ev)) return timed;
  if (seq <= state.lastSeq) return timed; // already applied (replay overlap)
  const gap = state.lastSeq >= 0 && seq > state.lastSeq + 1;
  const logged = { ...ev, seq: num(ev.seq) ?? seq, t: num(ev.t) ?? 0 } as LoggedEvent; // content keeps the log seq
  const applied = tidy(applyEventContent(timed, logged, limits, nowMs), nowMs, limits);
  const clocks = parseDiveClocks(msg.dive_clocks);
  const next = clocks === null ? applied : { ...applied, diveClocks: clocks };
  return {
    ...next, lastSeq: seq, serverSeq: Math.max(state.serverSeq, seq), eventsApplied: state.eventsApplied + 1,
    gaps: state.gaps + (gap ? 1 : 0), needsResync: state.needsResync || gap,
  };
}

/** The reducer. `nowMs` is the client's monotonic clock in ms when the message arrived. */
export function reduce(
  state: ConsoleState, msg: ServerMessage | LocalAction, nowMs: number, limits: Limits = DEFAULT_LIMITS,
): ConsoleState {
  switch (msg.type) {
    case "snapshot":
      return applySnapshot(state, msg, nowMs, limits);
    case "event":
      return applyEvent(state, msg, nowMs, limits);
    case "heartbeat":
      return {
        ...tidy(withClock(state, num(msg.server_time) ?? state.serverTime, nowMs), nowMs, limits),
        serverSeq: Math.max(state.serverSeq, num(msg.seq) ?? -1),
      };
    case "health": {
      const health = parseHealth(msg.health);
      return health === null ? state : { ...state, health };
    }
    case "reset":
      return initialState();
    case "proposal_gone":
      return proposalGone(state, msg.id, msg.status, msg.by, nowMs);
    case "modes": {
      const modes = parseModes(msg.modes, state.modes);
      const next = modes === state.modes ? state : { ...state, modes };
      return msg.suspended === undefined ? next
        : { ...next, autonomySuspended: isObj(msg.suspended) ? msg.suspended : null };
    }
    default:
      return state;
  }
}

/** Clear the resync flag once the client has asked the server for a snapshot. */
export function resyncRequested(state: ConsoleState): ConsoleState {
  return state.needsResync ? { ...state, needsResync: false } : state;
}
