/**
 * The UAV as the console sees it: a typed view of the merged `uav_telemetry` payloads, which actions its state
 * allows (QGroundControl-style: no takeoff while airborne, no go-to on the deck), the key a confirmation assumes,
 * and the reachable-radius estimate. Pure: times and clocks are arguments.
 * Altitudes metres above home (the boat); speeds m/s; headings compass degrees; times seconds.
 */
import { distanceM, formatDistance } from "../geo/geodesy";
import { isObj, num } from "./parse";
import type { ConsoleState } from "./types";

export interface UavView {
  t: number | null;
  lat: number | null;
  lon: number | null;
  alt_m: number | null;
  heading_deg: number | null;
  groundspeed_mps: number | null;
  battery_pct: number | null;
  battery_v: number | null;
  remaining_flight_s: number | null;
  mode: string | null;
  armed: boolean | null;
  landed: string | null;
  /** "ok" | "lost" as the server reported it */
  link: string;
  airborne: boolean;
}

export type UavAction = "takeoff" | "goto" | "orbit" | "land" | "stop" | "rtl";

/** Telemetry comes at 2 Hz; this long (client ms) without any and the console says it is silent. */
export const TELEMETRY_SILENT_MS = 3000;

/** Assumptions of the reach estimate when the server does not say (config [safety] defaults). */
export const REACH_DEFAULTS = { reserveS: 120, cruiseMps: 10 };

/** Grounded farther than this from the boat (m), the UAV came down off the deck (config [safety] deck_m). */
export const OFF_DECK_M = 100;

/** Descent rate (m/s) of the return estimate (config [safety] descent_mps), and the warning's lead (s). */
export const RETURN_DEFAULTS = { descentMps: 1.5, warnLeadS: 60 };

const RETURNING_MODES = new Set(["RTL", "LAND", "AUTO.RTL", "AUTO.LAND"]);

function str(v: unknown): string | null {
  return typeof v === "string" ? v : null;
}

export function uavView(uav: Record<string, unknown> | null): UavView | null {
  if (!isObj(uav)) return null;
  const landed = str(uav.landed);
  const alt = num(uav.alt_m);
  const airborne = landed !== null && landed !== "unknown"
    ? landed === "in_air" || landed === "taking_off" || landed === "landing"
    : alt !== null && alt > 1;
  return {
    t: num(uav.t), lat: num(uav.lat), lon: num(uav.lon), alt_m: alt, heading_deg: num(uav.heading_deg),
    groundspeed_mps: num(uav.groundspeed_mps), battery_pct: num(uav.battery_pct), battery_v: num(uav.battery_v),
    remaining_flight_s: num(uav.remaining_flight_s), mode: str(uav.mode),
    armed: typeof uav.armed === "boolean" ? uav.armed : null, landed, link: str(uav.link) ?? "ok", airborne,
  };
}

/** "ok", "lost" (the server says so) or "silent" (no telemetry for TELEMETRY_SILENT_MS on the tablet's clock). */
export function linkState(state: ConsoleState, nowMs: number): "ok" | "lost" | "silent" | "none" {
  const v = uavView(state.uav);
  if (v === null) return "none";
  if (v.link !== "ok") return "lost";
  if (state.uavReceivedAtMs !== null && nowMs - state.uavReceivedAtMs > TELEMETRY_SILENT_MS) return "silent";
  return "ok";
}

/**
 * The actions the vehicle's state allows, in display order. STOP and RETURN are always there while a UAV is
 * known (they are the safe actions; the server allows them whatever the battery or area); the rest need a good
 * link: takeoff only on the deck, go-to / orbit / land only in the air.
 */
export function allowedActions(v: UavView | null, link: string): UavAction[] {
  if (v === null) return [];
  const out: UavAction[] = [];
  if (link === "ok") {
    if (!v.airborne) out.push("takeoff");
    else out.push("goto", "orbit", "land");
  }
  out.push("stop", "rtl");
  return out;
}

/** What a confirmation assumed about the vehicle: a change of any of these cancels it. */
export function vehicleKey(v: UavView | null, link: string): string {
  if (v === null) return "none";
  return [v.mode ?? "?", String(v.armed), link, v.landed ?? (v.airborne ? "air" : "ground")].join("|");
}

/**
 * Reachable radius around the boat (m) for the remaining flight time: out and back at cruise speed with the reserve
 * kept, i.e. (remaining - reserve) / 2 x cruise. An estimate: it ignores climb, wind and the boat's own motion.
 */
export function reachRadiusM(remainingS: number | null, reserveS: number = REACH_DEFAULTS.reserveS,
  cruiseMps: number = REACH_DEFAULTS.cruiseMps): number | null {
  if (remainingS === null) return null;
  return Math.max(0, (remainingS - reserveS) / 2) * cruiseMps;
}

/** The battery reserve the server keeps (s): the newest proposal says it; else the config default. */
export function reserveS(state: ConsoleState): number {
  for (let i = state.proposals.length - 1; i >= 0; i--) {
    const r = num(state.proposals[i].reserve_s);
    if (r !== null) return Math.max(r, 0);
  }
  return REACH_DEFAULTS.reserveS;
}

/** Metres from a grounded UAV to the boat when that is more than OFF_DECK_M (it is down at sea), else null. */
export function offDeckM(state: ConsoleState): number | null {
  const v = uavView(state.uav);
  const b = state.boat;
  if (v === null || v.airborne || v.lat === null || v.lon === null || b === null) return null;
  const d = distanceM(v.lat, v.lon, b.lat, b.lon);
  return d > OFF_DECK_M ? d : null;
}

export interface ReturnWarning {
  /** seconds of flight left */
  leftS: number;
  /** seconds the way back needs, reserve included (an estimate: straight to the boat's last fix, then down) */
  needS: number;
  distanceM: number;
}

/**
 * The UAV should turn for home now: airborne, not already returning or landing, and its flight time left is within
 * RETURN_DEFAULTS.warnLeadS of what the way back needs with the reserve kept. The way back is a straight cruise to the
 * boat's last fix and the descent; it ignores wind and the boat's own motion, as the reach ring does. Else null.
 */
export function returnWarning(state: ConsoleState, cruiseMps: number = REACH_DEFAULTS.cruiseMps,
  descentMps: number = RETURN_DEFAULTS.descentMps): ReturnWarning | null {
  const v = uavView(state.uav);
  const b = state.boat;
  if (v === null || !v.airborne || v.remaining_flight_s === null || v.lat === null || v.lon === null || b === null) {
    return null;
  }
  if (v.mode !== null && RETURNING_MODES.has(v.mode)) return null;
  const dist = distanceM(v.lat, v.lon, b.lat, b.lon);
  const needS = dist / cruiseMps + Math.max(v.alt_m ?? 0, 0) / descentMps + reserveS(state);
  return v.remaining_flight_s <= needS + RETURN_DEFAULTS.warnLeadS
    ? { leftS: v.remaining_flight_s, needS, distanceM: dist } : null;
}

/** "12:05" (min:s), or "1 h 02 min" for long times. */
export function formatFlightTime(s: number | null): string {
  if (s === null) return "—";
  const t = Math.max(0, Math.round(s));
  if (t >= 3600) return `${Math.floor(t / 3600)} h ${String(Math.floor((t % 3600) / 60)).padStart(2, "0")} min`;
  return `${Math.floor(t / 60)}:${String(t % 60).padStart(2, "0")}`;
}

/** The dive clocks' UAV line: the flight left to set against the surfacings, or, for a UAV down at sea, that
 * (its battery is no flight for this encounter); "" without telemetry. */
export function flightLeftText(state: ConsoleState): string {
  const v = uavView(state.uav);
  if (v === null) return "";
  const off = offDeckM(state);
  if (off !== null) return `· UAV down at sea ${formatDistance(off)} from the boat`;
  return v.remaining_flight_s === null ? "" : `· UAV flight left ${formatFlightTime(v.remaining_flight_s)}`;
}

export const ACTION_LABEL: Record<UavAction, string> = {
  takeoff: "Take off", goto: "Go to", orbit: "Orbit", land: "Land", stop: "STOP", rtl: "RETURN",
};
