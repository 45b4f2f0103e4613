/**
 * Console state and the server messages that change it (docs/protocol.md).
 * Times are seconds (UTC epoch live and in the demo); positions WGS84 degrees;
 * bearings compass degrees clockwise from true north.
 */

/** One boat track point: [t, lon, lat]. */
export type TrackPoint = [number, number, number];

export interface BoatState {
  t: number;
  lat: number;
  lon: number;
  heading_deg: number | null;
  cog_deg: number | null;
  sog_mps: number | null;
}

export interface ArrayPose {
  lat: number;
  lon: number;
  heading_deg: number;
}

/** A detection's two world bearings (the mirror pair), its std and amplitude: [b1, b2, std_deg, amp_db]. */
export type BearingPair = [number, number, number | null, number | null];

export interface AcousticBatch {
  seq: number;
  t: number;
  array: ArrayPose;
  bearings: BearingPair[];
}

export interface Candidate {
  lon: number;
  lat: number;
  weight: number;
  sd_m: number;
}

/** A particle: [lon, lat, weight]. */
export type Particle = [number, number, number];

export interface Belief {
  id: string;
  status: string;
  candidates: Candidate[];
  particles: Particle[];
  /** the mirror ambiguity is resolved (one candidate); null when the server did not say */
  resolved: boolean | null;
  /** when the current status began / the last cluster matched (s); null when unknown */
  status_since_t: number | null;
  last_match_t: number | null;
}

/** One AOA cluster of the latest batch (estimator snapshot `clusters`): a group's mean bearing as a mirror pair. */
export interface Cluster {
  t: number;
  /** world bearings of the mirror pair, compass degrees */
  bearings: [number, number];
  axis_deg: number | null;
  std_deg: number | null;
  amplitude_db: number | null;
  n: number;
  /** id of the belief it matched, or null (unmatched) */
  belief: string | null;
  array: ArrayPose;
}

export interface BeliefSnapshot {
  t: number;
  beliefs: Belief[];
  clusters: Cluster[];
}

/** The UAV operating area of the check point ([safety] area_*): a circle, a polygon of [lat, lon], or both. */
export interface OperatingArea {
  circle: { lat: number; lon: number; radius_m: number } | null;
  polygon: [number, number][];
}

/**
 * A group's dive clock (server app/dive_clock.py): since when it dives or has been silent, and the dive model's
 * next surfacing window as absolute times (s); `start_t` / `end_t` are (5 %, 50 %, 95 %) quantiles conditioned on
 * the time already spent.
 */
export interface DiveClock {
  id: string;
  status: string;
  phase: "dive" | "surface";
  /** what `since_t` is: clicks_began | clicks_stopped | seen_diving */
  basis: string;
  since_t: number;
  /** snapshot time the window was computed at */
  t: number;
  at_surface: boolean;
  /** the window opens / is overdue: the 5 % / 95 % times of this whole dive (or surface stay) from since_t; fixed
   * while it lasts */
  opens_t: number;
  overdue_t: number;
  start_t: [number, number, number];
  end_t: [number, number, number];
  /** silent only: the estimator's odds (0..1) that the group is at the surface, not pausing in its dive; else null */
  p_surface: number | null;
}

export interface Rejected {
  total: number;
  by_source: Record<string, number>;
  by_reason: Record<string, number>;
}

export interface Health {
  status: string;
  last_seq: number | null;
  rejected: Rejected;
  uptime_s: number | null;
  encounter: string | null;
}

export interface Encounter {
  name: string;
  started_t: number | null;
}

/** Who decides one kind of UAV decision (docs/protocol.md, GET /api/v1/modes). */
export type DecisionKind = "takeoff" | "target" | "return";
export type DecisionMode = "manual" | "approve" | "autonomous";
export const DECISION_KINDS: readonly DecisionKind[] = ["takeoff", "target", "return"];

/** One `uav_command` event (a check, refusal, MAVLink send or ack), as the server logged it. */
export interface CommandRecord {
  t: number;
  command_id: string;
  kind: string;
  origin: string;
  stage: string;
  reason: string | null;
  /** params.final === "yes": the command's outcome (not an intermediate MAVLink step) */
  final: boolean;
  step: string | null;
  /** where a goto / orbit sends the UAV (params lat, lon, radius_m), else null */
  lat?: number | null;
  lon?: number | null;
  radiusM?: number | null;
}

/** A proposal that just left the pending list, shown briefly ("approved by operator", "expired"...). */
export interface ResolvedProposal {
  id: string;
  kind: string;
  action: string;
  status: "approved" | "auto_approved" | "rejected" | "superseded" | "expired" | "withdrawn" | string;
  by: string | null;
  /** the server's reason, for a withdrawn one ("a return is under way (the operator's RTL)") */
  note?: string | null;
  /** client monotonic ms when the console learnt of it (the flash is timed on the tablet, not the server) */
  atMs: number;
}

/** Everything the map and panels draw. Unknown server fields are kept in `uav`/`advice`/`proposals` as-is. */
export interface ConsoleState {
  /** seq of the last snapshot or event applied; -1 before the first snapshot. */
  lastSeq: number;
  /** server_time of the last message (any type), seconds. */
  serverTime: number | null;
  /** client clock (ms, monotonic) when serverTime was received; lets a selector estimate "server now". */
  receivedAtMs: number | null;
  /** newest seq the server said it has (heartbeat), for a "behind by" readout. */
  serverSeq: number;
  encounter: Encounter | null;
  boatTrack: TrackPoint[];
  boat: BoatState | null;
  acoustic: AcousticBatch[];
  beliefs: BeliefSnapshot | null;
  /** dive clocks of the latest beliefs (snapshot `dive_clocks`, and with every belief_snapshot event) */
  diveClocks: DiveClock[];
  /** the check point's operating area (snapshot `safety`), null when none is configured */
  area: OperatingArea | null;
  /** the server's reserve guard sends the UAV home at the point of no return (snapshot `safety.auto_return`) */
  autoReturn: boolean;
  /** merged `uav_telemetry` payloads (flat: lat, lon, alt_m, battery_pct, mode, armed, landed, link, ...) */
  uav: Record<string, unknown> | null;
  /** client monotonic ms of the last uav_telemetry (or the snapshot carrying one): telemetry silence */
  uavReceivedAtMs: number | null;
  /** the UAV's positions while airborne: [t, lon, lat], oldest first (from uav_telemetry since connect) */
  uavTrack: TrackPoint[];
  /** recent uav_command records, oldest first */
  commands: CommandRecord[];
  /** per decision kind; null until the server said (snapshot `modes`) */
  modes: Record<DecisionKind, DecisionMode> | null;
  /** set after a mode change Rendezvous did not command (operator_action autonomy_suspended) until resumed */
  autonomySuspended: Record<string, unknown> | null;
  /** the server's reserve guard sent the UAV home in this flight (operator_action safety_return: t, reason,
   * home_s, left_s) until the UAV is on the ground; the guard acts once a flight */
  safetyReturn: Record<string, unknown> | null;
  /** pending proposals (expired ones are moved to `resolved` as the server clock passes expires_t) */
  proposals: Record<string, unknown>[];
  /** proposals resolved recently, newest last */
  resolved: ResolvedProposal[];
  /** server seconds per client second (1 live; the demo's replay clock runs faster), estimated from messages */
  clockRate: number;
  /** [server_time, client ms] the rate is measured from */
  rateAnchor: [number, number] | null;
  advice: Record<string, unknown> | null;
  health: Health | null;
  /** counters, for the diagnostics panel and tests */
  snapshots: number;
  eventsApplied: number;
  gaps: number;
  /** set when a seq gap was seen; the ws client then asks for a fresh snapshot */
  needsResync: boolean;
}

export interface LoggedEvent {
  seq: number;
  type: string;
  t: number;
  payload: Record<string, unknown>;
}

export interface SnapshotMessage {
  type: "snapshot";
  seq: number;
  server_time: number;
  state: Record<string, unknown>;
}

export interface EventMessage {
  type: "event";
  seq: number;
  server_time: number;
  event: LoggedEvent;
  /** derived by the server for display, with belief_snapshot events */
  dive_clocks?: unknown;
}

export interface HeartbeatMessage {
  type: "heartbeat";
  seq: number;
  server_time: number;
}

export type ServerMessage = SnapshotMessage | EventMessage | HeartbeatMessage;

/** Actions the client itself dispatches (not from the websocket). */
export type LocalAction =
  | { type: "health"; health: unknown }
  | { type: "reset" }
  /** a REST answer that told us a proposal is no longer pending (e.g. 409 "proposal expired") */
  | { type: "proposal_gone"; id: string; status: string; by: string | null }
  /** modes as GET/POST /api/v1/modes returned them */
  | { type: "modes"; modes: unknown; suspended?: unknown };

/** Retention limits (seconds of data time, counts). */
export interface Limits {
  trackWindowS: number;
  maxTrackPoints: number;
  acousticWindowS: number;
  maxAcousticBatches: number;
  uavTrackWindowS: number;
  maxUavTrackPoints: number;
  maxCommands: number;
  /** how long (client ms) a resolved proposal stays in `resolved` */
  resolvedKeepMs: number;
}

export const DEFAULT_LIMITS: Limits = {
  trackWindowS: 2 * 3600,
  maxTrackPoints: 8000,
  acousticWindowS: 600,
  maxAcousticBatches: 400,
  uavTrackWindowS: 2 * 3600,
  maxUavTrackPoints: 4000,
  maxCommands: 60,
  resolvedKeepMs: 15_000,
};
