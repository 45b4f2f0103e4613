/**
 * Top bar: encounter, connection indicator (connected / reconnecting / offline), stale-data indicator,
 * role, and the action buttons (centre on boat, theme, layers, log out).
 */
import type { LinkState } from "../net/ws_client";
import type { Staleness } from "../state/selectors";
import type { ConsoleState } from "../state/types";
import { formatAge, h, setAttrs, setText } from "./dom";

const LINK_TEXT: Record<LinkState, string> = {
  connecting: "Connecting…", connected: "Live", reconnecting: "Reconnecting…", offline: "Offline", stopped: "Stopped",
};

function crosshair(): Node {
  const span = h("span", { class: "icon-label" });
  span.innerHTML = '<svg viewBox="0 0 24 24" width="22" height="22" aria-hidden="true" fill="none" stroke="currentColor"'
    + ' stroke-width="2"><circle cx="12" cy="12" r="7"/><path d="M12 1v6M12 17v6M1 12h6M17 12h6"/></svg>'
    + '<span class="btn-label">Boat</span>';
  return span;
}

/** The theme button: a half-filled disc, and its label (hidden on narrow screens, as the Boat button's). */
function contrast(): Node {
  const span = h("span", { class: "icon-label" });
  span.innerHTML = '<svg viewBox="0 0 24 24" width="22" height="22" aria-hidden="true" stroke="currentColor"'
    + ' stroke-width="2"><circle cx="12" cy="12" r="9" fill="none"/><path d="M12 3a9 9 0 0 1 0 18z" fill="currentColor"/>'
    + '</svg><span class="btn-label">Contrast</span>';
  return span;
}

export interface StatusBarActions {
  centre: () => void;
  theme: () => void;
  layers: () => void;
  logout: () => void;
}

export class StatusBar {
  readonly el: HTMLElement;
  readonly right: HTMLElement;
  private readonly link: HTMLElement;
  private readonly linkText: HTMLElement;
  private readonly stale: HTMLElement;
  private readonly encounter: HTMLElement;
  private readonly role: HTMLElement;
  private readonly boat: HTMLElement;

  constructor(actions: StatusBarActions) {
    this.linkText = h("span", { class: "link-text" }, LINK_TEXT.connecting);
    this.link = h("div", { class: "indicator link", "data-testid": "connection-indicator", "data-state": "connecting",
      role: "status", "aria-live": "polite" }, h("span", { class: "dot", "aria-hidden": "true" }), this.linkText);
    this.stale = h("div", { class: "indicator stale", "data-testid": "stale-indicator", "data-stale": "false",
      "data-kinds": "", role: "status" }, "No data yet");
    this.encounter = h("span", { class: "encounter", "data-testid": "encounter-name" }, "—");
    this.role = h("span", { class: "role-badge", "data-testid": "role-badge" }, "");
    const btn = (id: string, label: string | Node, fn: () => void, title: string) => {
      const b = h("button", { type: "button", class: "btn", "data-testid": id, title, "aria-label": title }, label);
      b.addEventListener("click", fn);
      return b;
    };
    this.boat = btn("center-boat", crosshair(), actions.centre, "Centre the map on the boat and follow it");
    setAttrs(this.boat, { "aria-pressed": "true" });
    this.right = h("div", { class: "bar-right" },
      this.boat,
      btn("layers-button", "Layers", actions.layers, "Show or hide map layers"),
      btn("theme-toggle", contrast(), actions.theme, "Switch the high-contrast theme"),
      this.role,
      btn("logout", "Log out", actions.logout, "Log out"));
    this.el = h("header", { class: "status-bar", "data-testid": "status-bar" },
      h("div", { class: "bar-left" }, h("strong", { class: "brand" }, "Rendezvous"), this.encounter),
      h("div", { class: "bar-mid" }, this.link, this.stale),
      this.right);
  }

  /** The Boat button shows whether the map follows the boat (pressed) or the operator moved it away. */
  setFollowing(on: boolean): void {
    setAttrs(this.boat, { "aria-pressed": String(on), "data-following": String(on) });
  }

  setRole(role: string): void {
    setText(this.role, role);
    setAttrs(this.role, { "data-role": role });
  }

  setLink(state: LinkState, attempt: number, nextRetryMs: number | null): void {
    setAttrs(this.link, { "data-state": state, "data-attempt": String(attempt) });
    const retry = state === "reconnecting" || state === "offline" ? ` (try ${attempt})` : "";
    setAttrs(this.link, { "data-next-retry-ms": nextRetryMs === null ? "" : String(nextRetryMs) });
    setText(this.linkText, LINK_TEXT[state] + retry);
    setAttrs(this.link, { title: LINK_TEXT[state] + retry });
  }

  setData(state: ConsoleState, stale: Staleness): void {
    setText(this.encounter, state.encounter?.name ?? state.health?.encounter ?? "no encounter");
    const any = stale.staleKinds.length > 0;
    setAttrs(this.stale, { "data-stale": String(any), "data-kinds": stale.staleKinds.join(" ") });
    if (state.boat === null && state.acoustic.length === 0) {
      const text = state.snapshots > 0 ? "No data yet" : "Waiting for server";
      setText(this.stale, text);
      setAttrs(this.stale, { title: text });
      return;
    }
    // What is stale comes first, so a bar too narrow for the whole line still shows it; otherwise beliefs, bearings,
    // boat (the boat's fixes come every second or two: its age says least).
    const ages: [string, number | null, boolean][] = [["beliefs", stale.beliefsAgeS, stale.beliefs],
      ["bearings", stale.acousticAgeS, stale.acoustic], ["boat", stale.boatAgeS, stale.boat]];
    const parts = [...ages.filter((a) => a[2]), ...ages.filter((a) => !a[2])]
      .flatMap(([what, age]) => (age === null ? [] : [`${what} ${formatAge(age)}`]));
    const text = `${any ? "STALE · " : ""}${parts.join(" · ")}`;
    setText(this.stale, text);
    setAttrs(this.stale, { title: text });  // the whole line, should a narrow bar cut it
  }
}
