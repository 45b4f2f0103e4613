/**
 * UAV command records (`uav_command` events: every check, refusal, MAVLink send and ack) and their summary per
 * command for the outcomes list. The vehicle's home following the boat (`set_home`) is bookkeeping, not a flight
 * command: it is kept in the state but left out of the summary.
 */
import { isObj, num } from "./parse";
import type { CommandRecord } from "./types";

export function parseCommand(v: unknown): CommandRecord | null {
  if (!isObj(v)) return null;
  const t = num(v.t);
  if (t === null || typeof v.command_id !== "string" || typeof v.kind !== "string" || typeof v.stage !== "string") {
    return null;
  }
  const params = isObj(v.params) ? v.params : {};
  return {
    t, command_id: v.command_id, kind: v.kind, origin: typeof v.origin === "string" ? v.origin : "?", stage: v.stage,
    reason: typeof v.reason === "string" ? v.reason : null, final: params.final === "yes",
    step: typeof params.step === "string" ? params.step : null,
    lat: num(params.lat), lon: num(params.lon), radiusM: num(params.radius_m),
  };
}

export interface ActiveTarget {
  kind: "goto" | "orbit";
  lat: number;
  lon: number;
  radiusM: number | null;
  origin: string;
}

/** Modes in which the UAV is not flying to a commanded point: returning, landing, braking, or flown by a pilot. */
const NOT_ON_COMMAND = new Set(["RTL", "SMART_RTL", "LAND", "BRAKE", "AUTO.RTL", "AUTO.LAND", "AUTO.PRECLAND",
  "LOITER", "POSHOLD", "ALT_HOLD", "STABILIZE", "ACRO", "MANUAL", "POSCTL", "ALTCTL", "STABILIZED"]);

/** Flight commands that replace whatever the UAV was doing. */
const FLIGHT_KINDS = new Set(["takeoff", "goto", "orbit", "rtl", "land", "stop"]);

/**
 * Where the UAV is flying on a command: the newest acknowledged flight command, when it is a go-to or an orbit and
 * the UAV is airborne in the mode that command leads to (not after a STOP, RTL or LAND, nor after a pilot or the
 * autopilot changed the mode). Null otherwise.
 */
export function activeTarget(records: CommandRecord[], airborne: boolean, mode: string | null): ActiveTarget | null {
  if (!airborne) return null;
  let latest: CommandRecord | null = null;
  const where = new Map<string, CommandRecord>();
  for (const r of records) {
    if (!FLIGHT_KINDS.has(r.kind)) continue;
    if (r.lat !== null && r.lat !== undefined && !where.has(r.command_id)) where.set(r.command_id, r);
    if (r.final && r.stage === "acked" && (latest === null || r.t >= latest.t)) latest = r;
  }
  if (latest === null || (latest.kind !== "goto" && latest.kind !== "orbit")) return null;
  if (mode !== null && NOT_ON_COMMAND.has(mode.toUpperCase())) return null;
  const at = latest.lat !== null && latest.lat !== undefined ? latest : where.get(latest.command_id);
  if (!at || at.lat === null || at.lat === undefined || at.lon === null || at.lon === undefined) return null;
  return { kind: latest.kind, lat: at.lat, lon: at.lon, radiusM: at.radiusM ?? null, origin: latest.origin };
}

export interface CommandSummary {
  command_id: string;
  kind: string;
  origin: string;
  /** the outcome if known (refused / acked / denied / timeout / failed), else the latest stage */
  stage: string;
  reason: string | null;
  done: boolean;
  t: number;
}

/** Stages that end a command. `refused` comes from the check point, the rest from the vehicle. */
const FINAL_STAGES = new Set(["refused", "denied", "timeout", "failed"]);

/** One line per flight command, newest first, at most `n`. */
export function commandSummaries(records: CommandRecord[], n = 5): CommandSummary[] {
  const byId = new Map<string, CommandSummary>();
  for (const r of records) {
    if (r.kind === "set_home") continue;
    const prev = byId.get(r.command_id);
    if (prev?.done && !(r.final || FINAL_STAGES.has(r.stage))) continue;
    const done = r.final || FINAL_STAGES.has(r.stage);
    byId.set(r.command_id, { command_id: r.command_id, kind: r.kind, origin: r.origin, stage: r.stage,
      reason: r.reason ?? prev?.reason ?? null, done, t: prev?.t ?? r.t });
  }
  return [...byId.values()].sort((a, b) => b.t - a.t).slice(0, n);
}

/** The newest refusal (or denial/failure) among flight commands, for the prominent banner. */
export function latestRefusal(records: CommandRecord[]): CommandSummary | null {
  const s = commandSummaries(records, 1)[0];
  return s !== undefined && s.done && s.stage !== "acked" ? s : null;
}
