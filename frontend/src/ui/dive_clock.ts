/**
 * Dive clocks in the UAV card, right under its battery clock (together they decide launch or wait): one row per
 * group with the time since its clicks began (diving) or stopped (silent / surfaced), where the dive model's next
 * surfacing window stands, and an alert (highlighted row + an assertive live region with an OK button) when a window
 * this tablet saw closed opens or a group it saw diving or silent is reported surfaced. State from state/dive_clock.ts; times on the server clock.
 */
import { diveClockViews, formatClock, newlyOpened, type DiveClockView, type WindowState } from "../state/dive_clock";
import type { ConsoleState } from "../state/types";
import { h, setAttrs, setText } from "./dom";

const BADGE: Record<WindowState, string> = {
  closed: "window closed", open: "WINDOW OPEN", overdue: "OVERDUE", surface: "AT SURFACE?",
};
const STATUS: Record<string, string> = { vocal: "diving", silent: "silent", surfaced: "surfaced" };

interface Row {
  el: HTMLElement;
  status: HTMLElement;
  clock: HTMLElement;
  since: HTMLElement;
  badge: HTMLElement;
  text: HTMLElement;
}

export class DiveClockPanel {
  readonly el: HTMLElement;
  private readonly list = h("ul", { class: "dive-list" });
  private readonly empty = h("p", { class: "muted", "data-testid": "dive-clocks-empty" }, "No groups yet.");
  private readonly flight = h("span", { class: "dive-flight", "data-testid": "dive-flight" }, "");
  private readonly alertText = h("span", { class: "dive-alert-text" });
  private readonly alertBox: HTMLElement;
  private readonly rows = new Map<string, Row>();
  private readonly seen = new Map<string, boolean>();
  /** groups whose window opened while watching and is not acknowledged yet */
  private alerts: string[] = [];

  constructor() {
    const ack = h("button", { type: "button", class: "btn", "data-testid": "dive-alert-ack" }, "OK");
    ack.addEventListener("click", () => { this.alerts = []; this.renderAlert([]); });
    this.alertBox = h("div", { class: "dive-alert", "data-testid": "dive-alert", role: "alert", hidden: true },
      this.alertText, ack);
    this.el = h("div", { class: "dive-clocks", "data-testid": "dive-clocks", "data-count": "0", "data-alerts": "0" },
      h("h3", {}, "Dive clocks ", this.flight), this.alertBox, this.empty, this.list);
  }

  /** flightLine: the UAV's line beside the title (state/uav.ts flightLeftText) */
  update(state: ConsoleState, now: number | null, flightLine: string): void {
    const stale = state.beliefs !== null && now !== null && now - state.beliefs.t > 60;
    const views = diveClockViews(state.diveClocks, now);
    const opened = newlyOpened(this.seen, views);
    this.seen.clear();
    for (const v of views) this.seen.set(v.id, v.alert);
    const alerting = new Set(views.filter((v) => v.alert).map((v) => v.id));
    this.alerts = [...this.alerts.filter((id) => alerting.has(id)), ...opened.filter((id) => !this.alerts.includes(id))];
    setText(this.flight, flightLine);
    this.empty.hidden = views.length > 0;
    for (const [id, row] of this.rows) if (!views.some((v) => v.id === id)) { row.el.remove(); this.rows.delete(id); }
    views.forEach((v, i) => {
      const row = this.rows.get(v.id) ?? this.row(v.id);
      this.fill(row, v, stale);
      if (this.list.children[i] !== row.el) this.list.insertBefore(row.el, this.list.children[i] ?? null);
    });
    setAttrs(this.el, { "data-count": String(views.length), "data-alerts": String(this.alerts.length) });
    this.renderAlert(views.filter((v) => this.alerts.includes(v.id)));
  }

  private row(id: string): Row {
    const status = h("span", { class: "dive-status" });
    const clock = h("span", { class: "dive-time", "data-testid": "dive-since" });
    const since = h("span", { class: "dive-since" });
    const badge = h("span", { class: "dive-badge", "data-testid": "dive-window" });
    const text = h("p", { class: "dive-text", "data-testid": "dive-text" });
    const el = h("li", { class: "dive-row", "data-testid": "dive-clock", "data-id": id },
      h("div", { class: "dive-head" }, h("span", { class: "dive-id" }, id), status, badge),
      h("div", { class: "dive-clock-line" }, clock, since), text);
    const r: Row = { el, status, clock, since, badge, text };
    this.rows.set(id, r);
    return r;
  }

  private fill(r: Row, v: DiveClockView, stale: boolean): void {
    setAttrs(r.el, { "data-state": v.state, "data-status": v.status, "data-alert": String(v.alert),
      "data-stale": String(stale || v.stale), "data-since-s": String(Math.round(v.sinceS)),
      "data-opens-in-s": v.opensInS === null ? "" : String(Math.round(v.opensInS)) });
    r.el.className = `dive-row is-${v.state}${v.alert ? " is-alert" : ""}${stale || v.stale ? " is-stale" : ""}`;
    setText(r.status, STATUS[v.status] ?? v.status);
    r.status.className = `dive-status status-${v.status}`;
    setText(r.clock, formatClock(v.sinceS));
    setText(r.since, v.sinceLabel);
    setText(r.badge, BADGE[v.state]);
    setText(r.text, stale || v.stale ? `${v.text} (beliefs stale)` : v.text);
  }

  private renderAlert(views: DiveClockView[]): void {
    this.alertBox.hidden = views.length === 0;
    const text = views.map((v) => v.state === "surface" ? `${v.id} surfaced (estimator)`
      : v.state === "overdue" ? `${v.id}: surfacing overdue` : `${v.id}: surfacing window open`).join(" · ");
    setText(this.alertText, text);
    setAttrs(this.alertBox, { "data-ids": views.map((v) => v.id).join(",") });
  }
}
