/**
 * What an operator is about to do with the UAV: the one pending confirmation, the map pick of a go-to / orbit
 * point, the candidate sheet, the safe actions' second tap, and the result of the last request. Every command
 * goes to the server's single check point (POST /api/v1/uav/commands); nothing is sent unconfirmed.
 * Observers and science get no controls (`canCommand` is false) and the server refuses them anyway.
 */
import {
  resolveProposal, resumeAutonomy, sendUavCommand, setMode, type PostResult, type UavCommandBody,
} from "../net/commands";
import type { ProposalView } from "../state/proposals";
import type { Store } from "../state/store";
import type { ConsoleState, DecisionKind, DecisionMode } from "../state/types";
import { ACTION_LABEL, linkState, uavView, vehicleKey, type UavAction } from "../state/uav";
import { arm, cancelText, check, SAFE_TTL_MS, type ConfirmSpec, type Pending } from "./confirm";
import { commandsText, fmtPoint } from "./labels";

export interface CandidatePick {
  beliefId: string;
  status: string;
  index: number;
  lat: number;
  lon: number;
  weight: number;
  sdM: number;
}

export interface RequestResult {
  title: string;
  ok: boolean;
  stage: string | null;
  reason: string | null;
  atMs: number;
  /** "command" (UAV), "proposal", "mode" */
  scope: string;
}

/** Default altitude (m above the boat) for a go-to / orbit when the UAV is not already at a working height. */
export const DEFAULT_ALT_M = 30;
export const ORBIT_RADIUS_M = 100;

type Run = () => Promise<RequestResult>;

/** After a takeoff ACK, how long (client ms) to wait for the vehicle to report itself airborne. */
const AIRBORNE_WAIT_MS = 15_000;

export class UavControl {
  pending: Pending | null = null;
  private run: Run | null = null;
  pick: "goto" | "orbit" | null = null;
  candidate: CandidatePick | null = null;
  safeArmed: { action: "stop" | "rtl"; expiresMs: number } | null = null;
  result: RequestResult | null = null;
  cancelled: { text: string; atMs: number } | null = null;
  private inflight = 0;
  private readonly listeners = new Set<() => void>();

  constructor(private readonly store: Store, private readonly token: string, readonly role: string) {}

  /** a request is on its way to the server */
  get busy(): boolean {
    return this.inflight > 0;
  }

  get canCommand(): boolean {
    return this.role === "operator";
  }

  onChange(fn: () => void): void {
    this.listeners.add(fn);
  }

  private changed(): void {
    for (const l of this.listeners) l();
  }

  private key(state: ConsoleState = this.store.get()): string {
    return vehicleKey(uavView(state.uav), linkState(state, this.store.nowMs()));
  }

  private arm(spec: Omit<ConfirmSpec, "assumedKey"> & { assumedKey?: string | null }, run: Run): void {
    if (!this.canCommand) return;
    this.pending = arm({ ...spec, assumedKey: spec.assumedKey === undefined ? this.key() : spec.assumedKey },
      this.store.nowMs());
    this.run = run;
    this.pick = null;
    this.candidate = null;
    this.cancelled = null;
    this.changed();
  }

  private command(title: string, body: UavCommandBody): Run {
    return async () => {
      const r = await sendUavCommand(this.token, body);
      return { title, ok: r.ok, stage: r.stage, reason: r.reason, atMs: this.store.nowMs(), scope: "command" };
    };
  }

  /** The operator pressed an action button. Go-to / orbit first ask for a point on the map. */
  request(action: UavAction): void {
    if (!this.canCommand) return;
    if (action === "stop" || action === "rtl") { this.safeTap(action); return; }
    if (action === "goto" || action === "orbit") {
      this.cancel(null);
      this.pick = action;
      this.candidate = null;
      this.changed();
      return;
    }
    const title = action === "takeoff" ? "Take off" : "Land";
    const detail = action === "takeoff" ? "Arms, climbs to the server's takeoff altitude on the boat"
      : "Lands where it is now (RETURN flies back to the boat first)";
    this.arm({ action, title, detail, method: "hold" }, this.command(title, { kind: action }));
  }

  private workingAlt(): number {
    const v = uavView(this.store.get().uav);
    return v !== null && v.airborne && v.alt_m !== null && v.alt_m >= 10 ? Math.min(120, Math.round(v.alt_m))
      : DEFAULT_ALT_M;
  }

  /** A point tapped on the map while picking (or a candidate). */
  picked(lat: number, lon: number, label: string | null = null): void {
    const kind = this.pick;
    if (kind === null) {
      if (this.candidate !== null) this.closeCandidate(); // a tap elsewhere closes the candidate sheet
      return;
    }
    const alt = this.workingAlt();
    const where = label ?? fmtPoint(lat, lon);
    if (kind === "goto") {
      const title = `Go to ${where}`;
      this.arm({ action: "goto", title, detail: `at ${alt} m`, method: "hold", target: { lat, lon } },
        this.command(title, { kind: "goto", lat, lon, alt_m: alt }));
    } else {
      const title = `Orbit ${where}`;
      this.arm({ action: "orbit", title, detail: `radius ${ORBIT_RADIUS_M} m at ${alt} m`, method: "hold",
        target: { lat, lon, radiusM: ORBIT_RADIUS_M } },
      this.command(title, { kind: "orbit", lat, lon, alt_m: alt, radius_m: ORBIT_RADIUS_M }));
    }
  }

  /** A belief candidate was tapped: picks it while picking, else opens its sheet ("fly here"). */
  candidateTapped(c: CandidatePick): void {
    if (this.pick !== null) { this.picked(c.lat, c.lon, `${c.beliefId}#${c.index}`); return; }
    this.candidate = c;
    this.changed();
  }

  closeCandidate(): void {
    this.candidate = null;
    this.changed();
  }

  /** "Fly here" from the candidate sheet: a go-to, or a takeoff then the go-to when the UAV is on the deck. */
  flyHere(): void {
    const c = this.candidate;
    if (c === null || !this.canCommand) return;
    const v = uavView(this.store.get().uav);
    const label = `${c.beliefId}#${c.index}`;
    if (v !== null && v.airborne) {
      this.pick = "goto";
      this.picked(c.lat, c.lon, label);
      return;
    }
    const title = `Take off and fly to ${label}`;
    const go = this.command(title, { kind: "goto", lat: c.lat, lon: c.lon, alt_m: DEFAULT_ALT_M });
    const up = this.command(title, { kind: "takeoff" });
    this.arm({ action: "takeoff-goto", title, detail: `takeoff, then go-to at ${DEFAULT_ALT_M} m`, method: "hold",
      target: { lat: c.lat, lon: c.lon } }, async () => {
      const r = await up();
      if (!r.ok) return { ...r, title: `${title}: takeoff` };
      // The check point refuses a go-to until the vehicle reports itself airborne (a moment after the ACK).
      if (!(await this.waitFor((st) => uavView(st.uav)?.airborne === true, AIRBORNE_WAIT_MS))) {
        return { ...r, ok: false, stage: "timeout", reason: "took off, but the UAV never reported itself airborne: go-to not sent",
          title, atMs: this.store.nowMs() };
      }
      return go();
    });
  }

  /** STOP / RETURN: the first tap arms, the second (within SAFE_TTL_MS) sends. Any pending confirm is dropped.
   * `shownArmed`: the button still read "tap again" when tapped. That tap sends even if the window closed a moment
   * before the screen showed it (a busy tablet redraws late): the operator answered what the screen asked. */
  safeTap(action: "stop" | "rtl", shownArmed = false): void {
    if (!this.canCommand) return;
    const now = this.store.nowMs();
    if (this.safeArmed?.action === action && (now < this.safeArmed.expiresMs || shownArmed)) {
      this.safeArmed = null;
      void this.execute(this.command(ACTION_LABEL[action], { kind: action }));
      return;
    }
    this.cancel(null);
    this.safeArmed = { action, expiresMs: now + SAFE_TTL_MS };
    this.changed();
  }

  approve(p: ProposalView, verdict: "approve" | "reject"): void {
    const title = `${verdict === "approve" ? "Approve" : "Reject"} ${p.id}: ${p.action}${p.label ? ` ${p.label}` : ""}`;
    this.arm({ action: verdict, title, detail: p.reason, method: "hold", proposalId: p.id, assumedKey: verdict === "approve"
      ? this.key() : null, target: p.targetLat !== null && p.targetLon !== null
      ? { lat: p.targetLat, lon: p.targetLon } : undefined }, async () => {
      const r = await resolveProposal(this.token, p.id, verdict);
      if (!r.ok && r.status === 409) this.gone(p.id, r);
      return { title, ok: r.ok, stage: r.ok ? (verdict === "approve" ? "approved" : "rejected") : "refused",
        reason: r.ok ? commandsText(r.body) : r.reason + (r.by ? ` (by ${r.by})` : ""), atMs: this.store.nowMs(),
        scope: "proposal" };
    });
  }

  private gone(id: string, r: PostResult): void {
    const m = /^proposal (?:is )?(\w+)/.exec(r.reason ?? "");
    if (m) this.store.dispatch({ type: "proposal_gone", id, status: m[1], by: r.by });
  }

  /** Less autonomy is immediate; handing a decision kind to the planner alone needs a confirmation. */
  setMode(kind: DecisionKind, mode: DecisionMode): void {
    if (!this.canCommand) return;
    const run: Run = async () => {
      const r = await setMode(this.token, kind, mode);
      if (r.ok && r.body && typeof r.body === "object") this.store.dispatch({ type: "modes", modes: (r.body as { modes?: unknown }).modes });
      return { title: `${kind}: ${mode}`, ok: r.ok, stage: r.ok ? "set" : "refused", reason: r.reason,
        atMs: this.store.nowMs(), scope: "mode" };
    };
    if (mode !== "autonomous") { void this.execute(run); return; }
    this.arm({ action: "mode", title: `Make ${kind} decisions autonomous`,
      detail: "The planner's proposals of this kind fly without approval (still through the check point)",
      method: "hold", assumedKey: null }, run);
  }

  resume(): void {
    this.arm({ action: "resume", title: "Resume autonomy", detail: "after the pilot's takeover", method: "hold",
      assumedKey: null }, async () => {
      const r = await resumeAutonomy(this.token);
      if (r.ok) this.store.dispatch({ type: "modes", modes: null, suspended: (r.body as { autonomy_suspended?: unknown })?.autonomy_suspended ?? null });
      return { title: "Resume autonomy", ok: r.ok, stage: r.ok ? "resumed" : "refused", reason: r.reason,
        atMs: this.store.nowMs(), scope: "mode" };
    });
  }

  /** The hold completed (or the tap came): send what was pending, if it still stands. */
  confirm(): void {
    const p = this.pending, run = this.run;
    if (p === null || run === null) return;
    if (this.tick(this.store.get()) && this.pending === null) return;
    this.pending = null;
    this.run = null;
    void this.execute(run);
  }

  cancel(text: string | null = "Cancelled: nothing was sent."): void {
    const had = this.pending !== null || this.pick !== null;
    this.pending = null;
    this.run = null;
    this.pick = null;
    if (had && text !== null) this.cancelled = { text, atMs: this.store.nowMs() };
    if (had) this.changed();
  }

  private async execute(run: Run): Promise<void> {
    this.inflight++;
    this.changed();
    try {
      this.result = await run();
    } finally {
      this.inflight--;
      this.changed();
    }
  }

  /** Resolves true once `cond` holds for the store's state, false after `timeoutMs`. */
  private waitFor(cond: (s: ConsoleState) => boolean, timeoutMs: number): Promise<boolean> {
    if (cond(this.store.get())) return Promise.resolve(true);
    return new Promise((resolve) => {
      const stop = this.store.subscribe((st) => {
        if (!cond(st)) return;
        stop();
        clearTimeout(timer);
        resolve(true);
      });
      const timer = setTimeout(() => { stop(); resolve(false); }, timeoutMs);
    });
  }

  /** Drop a confirmation that expired or whose assumptions changed; expire the safe second tap. True if changed. */
  tick(state: ConsoleState): boolean {
    const now = this.store.nowMs();
    let changed = false;
    if (this.safeArmed !== null && now >= this.safeArmed.expiresMs) { this.safeArmed = null; changed = true; }
    if (this.pending !== null) {
      const ids = new Set(state.proposals.map((q) => String(q.id)));
      const c = check(this.pending, now, this.key(state), ids);
      if (c !== "armed") {
        this.cancelled = { text: cancelText(c, this.pending, state.resolved), atMs: now };
        this.pending = null;
        this.run = null;
        changed = true;
      }
    }
    if (changed) this.changed();
    return changed;
  }
}
