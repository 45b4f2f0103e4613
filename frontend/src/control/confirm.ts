/**
 * Confirm-to-act (as Cockpit and QGroundControl do it): an action the operator picked waits for a deliberate
 * confirmation - press and hold (`hold`) or, for the safe actions STOP and RETURN, one more tap (`tap`) - and is
 * dropped, sending nothing, when it expires or when what it assumed no longer holds: the vehicle's mode, armed,
 * link or landed state changed, or the proposal it approves left the queue. Pure: clocks are arguments (client ms).
 */

import type { ResolvedProposal } from "../state/types";

export type ConfirmMethod = "hold" | "tap";

export interface ConfirmSpec {
  /** stable name for tests and logs, e.g. "takeoff", "goto", "approve", "mode" */
  action: string;
  title: string;
  detail: string;
  method: ConfirmMethod;
  /** vehicleKey() when the operator picked the action; null = does not depend on the vehicle */
  assumedKey: string | null;
  /** the proposal it approves or rejects: cancelled once that is no longer pending */
  proposalId?: string;
  /** where it would fly, for the map */
  target?: { lat: number; lon: number; radiusM?: number };
}

export interface Pending extends ConfirmSpec {
  id: number;
  createdMs: number;
  expiresMs: number;
}

export type ConfirmCheck = "armed" | "expired" | "changed" | "gone";

/** How long an unconfirmed action stays armed (ms); the safe actions' second tap window is shorter. */
export const CONFIRM_TTL_MS = 8000;
export const SAFE_TTL_MS = 5000;
/** How long the hold must last (ms). */
export const HOLD_MS = 1000;

let nextId = 1;

export function arm(spec: ConfirmSpec, nowMs: number, ttlMs: number = CONFIRM_TTL_MS): Pending {
  return { ...spec, id: nextId++, createdMs: nowMs, expiresMs: nowMs + ttlMs };
}

/** Whether a pending confirmation still stands. `pendingIds`: the proposals still in the queue. */
export function check(p: Pending, nowMs: number, currentKey: string, pendingIds: ReadonlySet<string>): ConfirmCheck {
  if (nowMs >= p.expiresMs) return "expired";
  if (p.proposalId !== undefined && !pendingIds.has(p.proposalId)) return "gone";
  if (p.assumedKey !== null && p.assumedKey !== currentKey) return "changed";
  return "armed";
}

/** Seconds left, rounded up, for the countdown. */
export function secondsToExpiry(p: Pending, nowMs: number): number {
  return Math.max(0, Math.ceil((p.expiresMs - nowMs) / 1000));
}

export const CANCEL_TEXT: Record<Exclude<ConfirmCheck, "armed">, string> = {
  expired: "Not confirmed in time: nothing was sent.",
  changed: "The UAV's state changed (mode, armed, link or landed): confirm again.",
  gone: "The proposal is no longer pending: nothing was sent.",
};

/** Why a confirmation was dropped; one whose proposal was superseded names its successor. */
export function cancelText(c: Exclude<ConfirmCheck, "armed">, p: Pending,
  resolved: readonly ResolvedProposal[]): string {
  const r = c === "gone" && p.proposalId !== undefined ? resolved.find((x) => x.id === p.proposalId) : undefined;
  if (r?.status === "superseded") {
    return `${r.id} was superseded${r.by ? ` by ${r.by}` : ""}: nothing was sent. Check the new one and approve again.`;
  }
  if (r?.status === "withdrawn") return `${r.id} was withdrawn${r.note ? ` (${r.note})` : ""}: nothing was sent.`;
  return CANCEL_TEXT[c];
}
