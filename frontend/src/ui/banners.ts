/**
 * Banners across the top of the map, most urgent first: UAV link lost (from the first `link: "lost"` telemetry,
 * or no telemetry for 3 s), the UAV down off the deck, time to turn for home (flight left near what the way back
 * needs with the reserve; the server's reserve guard sends it home at the reserve itself), the guard's return once it
 * acted (until the UAV is down), a refused / denied / timed-out command with its reason, autonomy suspended after a mode
 * change Rendezvous did not command (a pilot, or the autopilot's own failsafe; Resume for an operator), anything
 * autonomous, and the go-to pick hint.
 */
import type { UavControl } from "../control/uav_control";
import { formatDistance } from "../geo/geodesy";
import { latestRefusal } from "../state/commands";
import type { ConsoleState } from "../state/types";
import { DECISION_KINDS } from "../state/types";
import { formatFlightTime, linkState, offDeckM, returnWarning } from "../state/uav";
import { h, setAttrs, setText } from "./dom";

/** A banner's text, and the same as its title: over the replay's map a banner is one line, cut with an ellipsis. */
function say(text: HTMLElement, value: string): void {
  setText(text, value);
  if (text.parentElement) setAttrs(text.parentElement, { title: value });
}

function banner(testid: string, cls: string, role = "status"): [HTMLElement, HTMLElement] {
  const text = h("span", { class: "banner-text" });
  return [h("div", { class: `banner ${cls}`, "data-testid": testid, role, hidden: true }, text), text];
}

export class Banners {
  readonly el: HTMLElement;
  private readonly link: HTMLElement;
  private readonly linkText: HTMLElement;
  private readonly offDeck: HTMLElement;
  private readonly offDeckText: HTMLElement;
  private readonly bingo: HTMLElement;
  private readonly bingoText: HTMLElement;
  private readonly safety: HTMLElement;
  private readonly safetyText: HTMLElement;
  private readonly refusal: HTMLElement;
  private readonly refusalText: HTMLElement;
  private readonly suspended: HTMLElement;
  private readonly suspendedText: HTMLElement;
  private readonly auto: HTMLElement;
  private readonly autoText: HTMLElement;
  private readonly pick: HTMLElement;
  private readonly pickText: HTMLElement;
  private dismissed = "";
  private lostSinceMs: number | null = null;

  constructor(private readonly control: UavControl) {
    [this.link, this.linkText] = banner("uav-link-alarm", "is-alarm", "alert");
    [this.offDeck, this.offDeckText] = banner("uav-off-deck", "is-alarm", "alert");
    [this.bingo, this.bingoText] = banner("uav-return-warning", "is-alarm", "alert");
    [this.safety, this.safetyText] = banner("uav-safety-return", "is-warn", "alert");
    [this.refusal, this.refusalText] = banner("uav-refusal", "is-alarm", "alert");
    [this.suspended, this.suspendedText] = banner("autonomy-suspended-banner", "is-warn");
    [this.auto, this.autoText] = banner("autonomy-banner", "is-auto");
    [this.pick, this.pickText] = banner("pick-hint", "is-info");
    const dismiss = h("button", { type: "button", class: "btn", "data-testid": "uav-refusal-dismiss",
      "aria-label": "Dismiss" }, "OK");
    dismiss.addEventListener("click", () => { this.dismissed = this.refusal.dataset.commandId ?? ""; this.refusal.hidden = true; });
    this.refusal.append(dismiss);
    if (control.canCommand) {
      const resume = h("button", { type: "button", class: "btn btn-primary", "data-testid": "resume-autonomy" }, "Resume");
      resume.addEventListener("click", () => control.resume());
      this.suspended.append(resume);
    }
    const cancel = h("button", { type: "button", class: "btn", "data-testid": "pick-cancel" }, "Cancel");
    cancel.addEventListener("click", () => control.cancel(null));
    this.pick.append(cancel);
    this.el = h("div", { class: "banners", "data-testid": "banners" }, this.link, this.offDeck, this.bingo,
      this.safety, this.refusal, this.suspended, this.auto, this.pick);
  }

  update(state: ConsoleState, nowMs: number): void {
    const link = linkState(state, nowMs);
    const bad = link === "lost" || link === "silent";
    if (bad && this.lostSinceMs === null) this.lostSinceMs = nowMs;
    if (!bad) this.lostSinceMs = null;
    this.link.hidden = !bad;
    setAttrs(this.link, { "data-state": link });
    if (bad) {
      const secs = Math.round((nowMs - (this.lostSinceMs ?? nowMs)) / 1000);
      say(this.linkText, link === "lost"
        ? `UAV LINK LOST (${secs} s) — the autopilot's failsafe flies it; commands are refused until it is back`
        : `NO UAV TELEMETRY for ${Math.round((nowMs - (state.uavReceivedAtMs ?? nowMs)) / 1000)} s — check the server link`);
    }

    const off = offDeckM(state);
    this.offDeck.hidden = off === null;
    if (off !== null) {
      say(this.offDeckText, `UAV DOWN ${formatDistance(off)} FROM THE BOAT — it landed off the deck: recover it; `
        + "no takeoff from there");
    }

    const warn = returnWarning(state);
    this.bingo.hidden = warn === null;
    if (warn) {
      setAttrs(this.bingo, { "data-left-s": String(Math.round(warn.leftS)), "data-need-s": String(Math.round(warn.needS)) });
      say(this.bingoText, `RETURN NOW: ${formatFlightTime(warn.leftS)} of flight left; the way back `
        + `(${formatDistance(warn.distanceM)}) needs about ${formatFlightTime(warn.needS)} with the reserve`
        + (state.autoReturn && state.safetyReturn === null ? ". If no one does, Rendezvous sends it home at the reserve"
          : ""));
    }

    const sent = state.safetyReturn;
    this.safety.hidden = sent === null;
    if (sent) {
      const reason = typeof sent.reason === "string" ? ` (${sent.reason})` : "";
      say(this.safetyText, `SAFETY RETURN: Rendezvous sent the UAV home at the battery reserve${reason}. `
        + "STOP holds it where it is; Rendezvous will not send it home again in this flight.");
    }

    const r = latestRefusal(state.commands);
    const showRefusal = r !== null && r.command_id !== this.dismissed;
    this.refusal.hidden = !showRefusal;
    if (showRefusal && r) {
      setAttrs(this.refusal, { "data-command-id": r.command_id, "data-stage": r.stage, "data-kind": r.kind });
      say(this.refusalText, `${r.kind.toUpperCase()} ${r.stage.toUpperCase()}: ${r.reason ?? "no reason given"}`);
    }

    const sus = state.autonomySuspended;
    this.suspended.hidden = sus === null;
    if (sus) {
      const from = typeof sus.from === "string" ? sus.from : "?";
      const to = typeof sus.to === "string" ? sus.to : "?";
      const said = typeof sus.statustext === "string" && sus.statustext ? ` (the autopilot’s last message before it: “${sus.statustext}”)` : "";
      say(this.suspendedText, `AUTONOMY SUSPENDED: the mode changed ${from} → ${to}, not by Rendezvous: a pilot or `
        + `the autopilot's own failsafe${said}. Nothing flies on its own until resumed.`);
    }

    const autonomous = DECISION_KINDS.filter((k) => state.modes?.[k] === "autonomous");
    this.auto.hidden = autonomous.length === 0;
    setAttrs(this.auto, { "data-kinds": autonomous.join(" ") });
    if (autonomous.length) {
      say(this.autoText, `AUTONOMOUS: ${autonomous.join(", ")} — the planner acts without approval${sus ? " (suspended)" : ""}`);
    }

    const picking = this.control.pick;
    this.pick.hidden = picking === null;
    setAttrs(this.pick, { "data-kind": picking ?? "" });
    if (picking) say(this.pickText, `Tap the map or a whale candidate: where to ${picking === "goto" ? "go" : "orbit"}`);
  }
}
