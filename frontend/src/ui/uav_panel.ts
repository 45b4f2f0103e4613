/**
 * The UAV card in the dock: link, mode, armed, altitude, speed, battery, remaining flight time and the reach
 * estimate; right under them the groups' dive clocks (ui/dive_clock.ts, shown with or without a UAV); the actions
 * its state allows (operator only); the last request's answer; the latest commands with their stage and reason
 * (uav_command events, whoever sent them).
 */
import type { UavControl } from "../control/uav_control";
import { formatDistance } from "../geo/geodesy";
import { commandSummaries } from "../state/commands";
import { serverNow } from "../state/selectors";
import type { ConsoleState } from "../state/types";
import {
  ACTION_LABEL, allowedActions, flightLeftText, formatFlightTime, linkState, offDeckM, reachRadiusM, reserveS, uavView,
  type UavAction,
} from "../state/uav";
import { DiveClockPanel } from "./dive_clock";
import { h, setAttrs, setText } from "./dom";

const LINK_TEXT: Record<string, string> = { ok: "link ok", lost: "LINK LOST", silent: "no telemetry", none: "no UAV" };
const RESULT_MS = 20_000;

function field(label: string, testid: string): [HTMLElement, HTMLElement] {
  const value = h("span", { class: "value", "data-testid": testid }, "—");
  return [h("div", { class: "field" }, h("span", { class: "label" }, label), value), value];
}

export class UavPanel {
  readonly el: HTMLElement;
  private readonly body: HTMLElement;
  private readonly rest: HTMLElement;
  private readonly dive = new DiveClockPanel();
  private readonly none = h("p", { class: "muted", "data-testid": "uav-none" }, "No UAV telemetry yet.");
  private readonly v: Record<string, HTMLElement> = {};
  private readonly actions: HTMLElement;
  private readonly buttons = new Map<UavAction, HTMLButtonElement>();
  private readonly result = h("p", { class: "command-result", "data-testid": "command-result", role: "status",
    hidden: true });
  private readonly log = h("ol", { class: "command-log", "data-testid": "uav-commands" });
  private logKey = "-";

  constructor(private readonly control: UavControl) {
    const fields: [string, string, string][] = [
      ["link", "Link", "uav-link"], ["mode", "Mode", "uav-mode"], ["armed", "Armed", "uav-armed"],
      ["alt", "Altitude", "uav-alt"], ["speed", "Speed", "uav-speed"], ["battery", "Battery", "uav-battery"],
      ["remaining", "Flight left", "uav-remaining"], ["reach", "Reach est.", "uav-reach"],
    ];
    const grid = h("div", { class: "fields" });
    for (const [k, label, id] of fields) {
      const [row, value] = field(label, id);
      this.v[k] = value;
      grid.append(row);
    }
    this.actions = h("div", { class: "uav-actions", "data-testid": "uav-actions", role: "group",
      "aria-label": "UAV commands" });
    for (const a of ["takeoff", "goto", "orbit", "land"] as UavAction[]) {
      const b = h("button", { type: "button", class: "btn action", "data-testid": `uav-cmd-${a}`, hidden: true },
        ACTION_LABEL[a]);
      b.addEventListener("click", () => control.request(a));
      this.buttons.set(a, b);
      this.actions.append(b);
    }
    this.body = h("div", { class: "uav-body", hidden: true }, grid);
    this.rest = h("div", { class: "uav-body", hidden: true }, control.canCommand ? this.actions : "", this.result,
      h("h3", {}, "Latest commands"), this.log);
    this.el = h("section", { class: "dock-card uav-panel", "data-testid": "uav-panel", "data-link": "none" },
      h("h2", {}, "UAV"), this.none, this.body, this.dive.el, this.rest);
  }

  update(state: ConsoleState, nowMs: number): void {
    const v = uavView(state.uav);
    const link = linkState(state, nowMs);
    this.none.hidden = v !== null;
    this.body.hidden = v === null;
    this.rest.hidden = v === null;
    this.dive.update(state, serverNow(state, nowMs), flightLeftText(state));
    setAttrs(this.el, { "data-link": link, "data-airborne": String(v?.airborne ?? false), "data-mode": v?.mode ?? "",
      "data-armed": String(v?.armed ?? false) });
    if (v === null) return;
    setText(this.v.link, LINK_TEXT[link] ?? link);
    setAttrs(this.v.link, { "data-link": link });
    setText(this.v.mode, v.mode ?? "?");
    setText(this.v.armed, v.armed === null ? "?" : v.armed ? "ARMED" : "disarmed");
    setText(this.v.alt, v.alt_m === null ? "—" : `${v.alt_m.toFixed(1)} m`);
    setAttrs(this.v.alt, { "data-alt": v.alt_m === null ? "" : v.alt_m.toFixed(2) });
    setText(this.v.speed, v.groundspeed_mps === null ? "—" : `${v.groundspeed_mps.toFixed(1)} m/s`);
    setText(this.v.battery, v.battery_pct === null ? "—" : `${Math.round(v.battery_pct)} %`);
    setAttrs(this.v.battery, { "data-pct": v.battery_pct === null ? "" : String(v.battery_pct) });
    this.v.battery.classList.toggle("is-low", v.battery_pct !== null && v.battery_pct < 30);
    setText(this.v.remaining, formatFlightTime(v.remaining_flight_s));
    setAttrs(this.v.remaining, { "data-s": v.remaining_flight_s === null ? "" : String(v.remaining_flight_s) });
    const reach = reachRadiusM(v.remaining_flight_s, reserveS(state));
    setText(this.v.reach, reach === null ? "—" : formatDistance(reach));
    setAttrs(this.v.reach, { "data-m": reach === null ? "" : String(Math.round(reach)) });
    const allowed = new Set(allowedActions(v, link));
    // down at sea: nothing launches it (the check point refuses it too)
    if (offDeckM(state) !== null) allowed.delete("takeoff");
    for (const [a, b] of this.buttons) {
      b.hidden = !allowed.has(a);
      b.disabled = this.control.busy;
      b.classList.toggle("is-active", this.control.pick === a || this.control.pending?.action === a);
    }
    this.updateResult(nowMs);
    this.updateLog(state);
  }

  private updateResult(nowMs: number): void {
    const r = this.control.result;
    const show = r !== null && r.scope === "command" && nowMs - r.atMs < RESULT_MS;
    this.result.hidden = !show;
    if (!show || r === null) return;
    setAttrs(this.result, { "data-ok": String(r.ok), "data-stage": r.stage ?? "" });
    this.result.classList.toggle("is-bad", !r.ok);
    setText(this.result, `${r.title}: ${r.ok ? r.stage ?? "accepted" : `${r.stage ?? "refused"} — ${r.reason ?? "no reason given"}`}`);
  }

  private updateLog(state: ConsoleState): void {
    const list = commandSummaries(state.commands, 5);
    const key = list.map((c) => `${c.command_id}:${c.stage}`).join(",");
    if (key === this.logKey) return;
    this.logKey = key;
    this.log.replaceChildren(...(list.length === 0 ? [h("li", { class: "muted" }, "none yet")] : list.map((c) => {
      const bad = c.done && c.stage !== "acked";
      return h("li", { class: `command${bad ? " is-bad" : ""}`, "data-testid": "uav-command", "data-kind": c.kind,
        "data-stage": c.stage, "data-origin": c.origin, "data-command-id": c.command_id },
      h("span", { class: "kind" }, c.kind), h("span", { class: "stage" }, c.stage),
      h("span", { class: "origin" }, c.origin), c.reason ? h("span", { class: "reason" }, c.reason) : "");
    })));
  }
}
