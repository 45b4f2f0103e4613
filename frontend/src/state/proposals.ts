/**
 * Planner proposals (payload: backend contracts/proposals.py Proposal) as the approval queue shows them, and the
 * words for how one left the queue. Times are server seconds (UTC epoch live; the demo's replay clock).
 */
import { distanceM } from "../geo/geodesy";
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
  /** the id of the proposal this one replaces, if any */
  supersedes: string | null;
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
    supersedes: typeof p.supersedes === "string" ? p.supersedes : null,
  };
}

/** How a proposal revises the one it supersedes: same kind and target (a moved target: how far, m), or a change. */
export interface Revision {
  of: string;
  sameTarget: boolean;
  movedM: number | null;
}

export function revision(next: ProposalView, prev: ProposalView): Revision | null {
  if (next.supersedes !== prev.id) return null;
  const sameTarget = next.kind === prev.kind && next.action === prev.action && next.label === prev.label;
  const movedM = next.targetLat === null || next.targetLon === null || prev.targetLat === null ||
    prev.targetLon === null ? null : distanceM(prev.targetLat, prev.targetLon, next.targetLat, next.targetLon);
  return { of: prev.id, sameTarget, movedM };
}

/** "revises plan-00041: the target moved 120 m" / "replaces plan-00041 (target → g2#0)". */
export function revisionText(r: Revision, prev: ProposalView): string {
  if (r.sameTarget) {
    return r.movedM === null ? `revises ${r.of}` : `revises ${r.of}: the target moved ${Math.round(r.movedM)} m`;
  }
  return `replaces ${r.of} (${prev.kind} · ${prev.action}${prev.label ? ` → ${prev.label}` : ""})`;
}

/** Seconds left before it expires (server clock), or null if it has no expiry or the clock is unknown. */
export function secondsLeft(p: ProposalView, serverNow: number | null): number | null {
  if (p.expiresT === null || serverNow === null) return null;
  return p.expiresT - serverNow;
}

/** "approved by operator", "approved by autonomy", "rejected by operator", "superseded by plan-00002", "expired",
 * "withdrawn: the UAV is on the ground". */
export function resolutionText(r: Pick<ResolvedProposal, "status" | "by" | "note">): string {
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
    case "withdrawn":
      return r.note ? `withdrawn: ${r.note}` : "withdrawn";
    default:
      return r.status;
  }
}
