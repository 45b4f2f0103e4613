/**
 * Planner proposals (payload: backend contracts/proposals.py Proposal) as the approval queue shows them, and the
 * words for how one left the queue. Times are server seconds (UTC epoch live; the demo's replay clock).
 */
import { isObj, num } from "./parse";
import type { ResolvedProposal } from "./types";

export interface AlternativeView {
  action: string;
  label: string;
  expectedS: number | null;
  pRendezvous: number | null;
  roundTripS: number | null;
  chosen: boolean;
}

export interface ProposalView {
  id: string;
  kind: string;
  action: string;
  reason: string;
  targetLat: number | null;
  targetLon: number | null;
  label: string;
  expectedS: number | null;
  alternatives: AlternativeView[];
  beliefT: number | null;
  createdT: number | null;
  expiresT: number | null;
  commands: string[];
}

function s(v: unknown, fallback = ""): string {
  return typeof v === "string" ? v : fallback;
}

function targetLabel(group: unknown, cand: unknown): string {
  if (typeof group !== "string") return "";
  const c = num(cand);
  return c === null ? group : `${group}#${c}`;
}

export function proposalId(p: Record<string, unknown>): string | null {
  const id = p.id ?? p.proposal_id;
  return typeof id === "string" ? id : typeof id === "number" ? String(id) : null;
}

export function proposalView(p: Record<string, unknown>): ProposalView | null {
  const id = proposalId(p);
  if (id === null) return null;
  const alts = Array.isArray(p.alternatives) ? p.alternatives.filter(isObj) : [];
  const belief = isObj(p.belief) ? p.belief : {};
  const commands = Array.isArray(p.commands)
    ? p.commands.filter(isObj).map((c) => s(c.kind, "?")) : [];
  const target = targetLabel(p.group_id, p.candidate);
  return {
    id, kind: s(p.kind, "?"), action: s(p.action, s(p.kind, "?")), reason: s(p.reason),
    targetLat: num(p.target_lat), targetLon: num(p.target_lon),
    label: target, expectedS: num(p.expected_time_to_rendezvous_s),
    alternatives: alts.map((a) => ({
      action: s(a.action, "?"), label: targetLabel(a.group_id, a.candidate),
      expectedS: num(a.expected_time_to_rendezvous_s), pRendezvous: num(a.p_rendezvous),
      roundTripS: num(a.round_trip_s), chosen: a.chosen === true,
    })),
    beliefT: num(belief.t), createdT: num(p.created_t), expiresT: num(p.expires_t), commands,
  };
}

/** Seconds left before it expires (server clock), or null if it has no expiry or the clock is unknown. */
export function secondsLeft(p: ProposalView, serverNow: number | null): number | null {
  if (p.expiresT === null || serverNow === null) return null;
  return p.expiresT - serverNow;
}

/** "approved by operator", "approved by autonomy", "rejected by operator", "superseded by plan-00002", "expired". */
export function resolutionText(r: Pick<ResolvedProposal, "status" | "by">): string {
  switch (r.status) {
    case "approved":
      return `approved by ${r.by ?? "an operator"}`;
    case "auto_approved":
      return `approved by ${r.by ?? "autonomy"} (autonomous)`;
    case "rejected":
      return r.by ? `rejected by ${r.by}` : "rejected";
    case "superseded":
      return r.by ? `superseded by ${r.by}` : "superseded";
    case "expired":
      return "expired";
    default:
      return r.status;
  }
}
