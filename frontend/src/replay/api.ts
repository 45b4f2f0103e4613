/** REST calls the replay view makes (same origin, bearer token): encounters, timeline, events, beliefs, what-if. */
import { AuthError, NetError } from "../net/api";
import type { LoggedEvent } from "../state/types";

export class ApiError extends Error {
  constructor(readonly status: number, message: string) {
    super(message);
  }
}

async function call(path: string, token: string, init: RequestInit = {}): Promise<unknown> {
  let res: Response;
  try {
    res = await fetch(path, { ...init, cache: "no-store",
      headers: { Authorization: `Bearer ${token}`, Accept: "application/json", ...(init.headers ?? {}) } });
  } catch (err) {
    throw new NetError(`Server not reachable (${(err as Error).message}).`);
  }
  if (res.status === 401 || res.status === 403) throw new AuthError(res.status);
  if (!res.ok) {
    let detail = `${res.status}`;
    try {
      const body = await res.json() as { detail?: unknown };
      detail = typeof body.detail === "string" ? body.detail
        : Array.isArray(body.detail) ? body.detail.map((d) => describe(d)).join("; ") : detail;
    } catch { /* not JSON */ }
    throw new ApiError(res.status, detail);
  }
  return res.json();
}

/** One pydantic 422 item as "where: message". */
function describe(d: unknown): string {
  if (typeof d !== "object" || d === null) return String(d);
  const o = d as { loc?: unknown[]; msg?: unknown };
  return `${Array.isArray(o.loc) ? o.loc.slice(1).join(".") : ""}: ${String(o.msg ?? "")}`;
}

const enc = encodeURIComponent;

export interface EncounterInfo {
  name: string;
  kind: string | null;
  events: number;
  t_min: number | null;
  t_max: number | null;
}

export async function encounters(token: string): Promise<EncounterInfo[]> {
  const body = await call("api/v1/encounters", token) as { encounters?: unknown[] };
  return (body.encounters ?? []).filter((e): e is Record<string, unknown> => typeof e === "object" && e !== null)
    .map((e) => ({ name: String(e.name), kind: typeof e.kind === "string" ? e.kind : null,
      events: typeof e.events === "number" ? e.events : 0,
      t_min: typeof e.t_min === "number" ? e.t_min : null, t_max: typeof e.t_max === "number" ? e.t_max : null }));
}

export function timeline(token: string, name: string): Promise<unknown> {
  return call(`api/v1/encounters/${enc(name)}/timeline`, token);
}

/** The event types the replay map draws (beliefs come from the stored snapshots). */
export const FRAME_TYPES = ["boat_fix", "acoustic_aoa_batch", "uav_telemetry", "proposal", "proposal_resolution"];

/** One page of an encounter's events after `sinceSeq`. */
export async function eventsPage(token: string, name: string, sinceSeq: number, limit = 5000):
  Promise<{ events: LoggedEvent[]; next: number }> {
  const types = FRAME_TYPES.map((t) => `type=${t}`).join("&");
  const body = await call(`api/v1/events?encounter=${enc(name)}&${types}&since_seq=${sinceSeq}&limit=${limit}`,
    token) as { events?: LoggedEvent[]; next_seq?: number };
  return { events: body.events ?? [], next: body.next_seq ?? sinceSeq };
}

export function beliefsAt(token: string, name: string, t: number): Promise<unknown> {
  return call(`api/v1/encounters/${enc(name)}/beliefs/at?t=${t}`, token);
}

export function whatifSettings(token: string): Promise<unknown> {
  return call("api/v1/whatif/settings", token);
}

export interface WhatIfBody {
  settings: Record<string, Record<string, number | boolean>>;
  planner: boolean;
  seed?: number;
}

export function startWhatif(token: string, name: string, body: WhatIfBody): Promise<unknown> {
  return call(`api/v1/encounters/${enc(name)}/whatif`, token, { method: "POST", body: JSON.stringify(body),
    headers: { "Content-Type": "application/json" } });
}

export function getWhatif(token: string, name: string, id: string): Promise<unknown> {
  return call(`api/v1/encounters/${enc(name)}/whatif/${enc(id)}`, token);
}

export function whatifBeliefsAt(token: string, name: string, id: string, t: number): Promise<unknown> {
  return call(`api/v1/encounters/${enc(name)}/whatif/${enc(id)}/beliefs/at?t=${t}`, token);
}
