/**
 * The approval queue: the planner's pending proposals (shared by every tablet; the first approval counts) with
 * their reason, the expected time to rendezvous of each alternative, the belief snapshot they came from and a
 * countdown to their expiry on the server's clock; approve / reject behind the confirm bar. Proposals resolved
 * elsewhere leave with a short note ("approved by operator", "superseded", "expired"); a 409 shows its reason.
 * A proposal that supersedes a shown one takes its card's place (the planner re-proposes a drifting target every
 * ~40 s in a long dive; appended at the end, the Approve button moved under the operator's finger) and says what
 * changed ("revises plan-00041: the target moved 120 m").
 */
import type { UavControl } from "../control/uav_control";
import { proposalView, resolutionText, revision, revisionText, secondsLeft, type ProposalView } from "../state/proposals";
import type { ConsoleState } from "../state/types";
import { formatAge, h, setAttrs, setText } from "./dom";

const FLASH_MS = 8000;
const RESULT_MS = 20_000;

function fmtS(s: number | null): string {
  if (s === null) return "—";
  return s < 90 ? `${Math.round(s)} s` : formatAge(s);
}

function clock(t: number | null): string {
  if (t === null) return "?";
  return new Date(t * 1000).toISOString().slice(11, 19) + " UTC";
}

interface Card {
  el: HTMLElement;
  countdown: HTMLElement;
  age: HTMLElement;
  view: ProposalView;
  buttons: HTMLButtonElement[];
  manual: boolean;
}

function revisionLine(v: ProposalView, replaced: Card | undefined): HTMLElement[] {
  const r = replaced === undefined ? null : revision(v, replaced.view);
  if (r === null || replaced === undefined) return [];
  return [h("p", { class: "proposal-revision", "data-testid": "proposal-revision", "data-of": r.of },
    revisionText(r, replaced.view))];
}

export class ApprovalQueue {
  readonly el: HTMLElement;
  private readonly list = h("div", { class: "proposal-list" });
  private readonly empty = h("p", { class: "muted", "data-testid": "approval-empty" }, "No pending proposals.");
  private readonly flashes = h("ul", { class: "proposal-flashes", "aria-live": "polite" });
  private readonly result = h("p", { class: "proposal-result", "data-testid": "proposal-result", role: "status",
    hidden: true });
  private readonly count = h("span", { class: "count", "data-testid": "approval-count" }, "0");
  private cards = new Map<string, Card>();
  private flashKey = "";

  constructor(private readonly control: UavControl) {
    this.el = h("section", { class: "dock-card approval-queue", "data-testid": "approval-queue" },
      h("h2", {}, "Approvals ", this.count), this.empty, this.list, this.flashes, this.result);
  }

  private card(v: ProposalView, manual: boolean, replaced: Card | undefined): Card {
    const countdown = h("span", { class: "countdown", "data-testid": "proposal-countdown" });
    const age = h("span", { class: "belief-age" });
    const alts = h("table", { class: "alternatives", "data-testid": "proposal-alternatives" },
      h("thead", {}, h("tr", {}, h("th", {}, "alternative"), h("th", {}, "E[time to meet]"), h("th", {}, "P(meet)"))),
      h("tbody", {}, ...v.alternatives.map((a) => h("tr", { class: a.chosen ? "chosen" : "", "data-chosen": String(a.chosen) },
        h("td", {}, `${a.chosen ? "▶ " : ""}${a.action}${a.label ? ` ${a.label}` : ""}`), h("td", {}, fmtS(a.expectedS)),
        h("td", {}, a.pRendezvous === null ? "—" : `${Math.round(a.pRendezvous * 100)} %`)))));
    const buttons: HTMLButtonElement[] = [];
    const actions = h("div", { class: "proposal-actions" });
    if (this.control.canCommand && !manual) {
      for (const verdict of ["approve", "reject"] as const) {
        const b = h("button", { type: "button", class: `btn ${verdict === "approve" ? "btn-primary" : ""}`,
          "data-testid": `proposal-${verdict}` }, verdict === "approve" ? "Approve" : "Reject");
        b.addEventListener("click", () => this.control.approve(v, verdict));
        buttons.push(b);
        actions.append(b);
      }
    } else if (manual) {
      actions.append(h("span", { class: "muted" }, "advice only: this kind is manual"));
    }
    const el = h("article", { class: "proposal-card", "data-testid": "proposal-card", "data-id": v.id,
      "data-kind": v.kind, "data-status": "pending" },
    h("header", {}, h("strong", { class: "proposal-title" }, `${v.kind.toUpperCase()} · ${v.action}${v.label ? ` → ${v.label}` : ""}`),
      countdown),
    ...revisionLine(v, replaced),
    h("p", { class: "proposal-reason", "data-testid": "proposal-reason" }, v.reason),
    h("p", { class: "proposal-meta" }, `${v.id} · E[time to meet] ${fmtS(v.expectedS)} · commands: ${v.commands.join(" → ")}`),
    h("p", { class: "proposal-meta" }, `from beliefs at ${clock(v.beliefT)} `, age), alts, actions);
    return { el, countdown, age, view: v, buttons, manual };
  }

  update(state: ConsoleState, now: number | null, nowMs: number): void {
    const views = state.proposals.map(proposalView).filter((v): v is ProposalView => v !== null);
    const isManual = (v: ProposalView) => state.modes?.[v.kind as keyof NonNullable<ConsoleState["modes"]>] === "manual";
    const wanted = new Set(views.map((v) => v.id));
    // A card goes when its proposal does, and is rebuilt if its kind became (or stopped being) manual.
    const leaving = new Map<string, Card>();
    for (const [id, c] of this.cards) {
      if (!wanted.has(id) || c.manual !== isManual(c.view)) { leaving.set(id, c); this.cards.delete(id); }
    }
    for (const v of views) {
      if (this.cards.has(v.id)) continue;
      const old = v.supersedes === null ? undefined : leaving.get(v.supersedes);
      const c = this.card(v, isManual(v), old);
      this.cards.set(v.id, c);
      if (old !== undefined && v.kind !== "return") {
        old.el.replaceWith(c.el);
        leaving.delete(old.view.id);
      } else if (v.kind === "return") {
        // The one that cannot wait: first in the queue, and scrolled into view in the dock (a walkthrough found a
        // pending return scrolled 195 px above the dock's top while the UAV flew on to its battery failsafe).
        this.list.prepend(c.el);
        if (!c.manual) c.el.scrollIntoView({ block: "nearest" });
      } else {
        this.list.append(c.el);
      }
    }
    for (const c of leaving.values()) c.el.remove();
    setText(this.count, String(views.length));
    setAttrs(this.count, { "data-count": String(views.length) });
    this.empty.hidden = views.length > 0;
    for (const c of this.cards.values()) {
      const left = secondsLeft(c.view, now);
      const gone = left !== null && left <= 0;
      setText(c.countdown, left === null ? "" : gone ? "expired" : `expires in ${Math.ceil(left)} s`);
      setAttrs(c.countdown, { "data-s": left === null ? "" : left.toFixed(1) });
      setAttrs(c.el, { "data-status": gone ? "expired" : "pending" });
      c.countdown.classList.toggle("is-urgent", left !== null && left < 10);
      const beliefAge = now === null || c.view.beliefT === null ? "" : `(${fmtS(Math.max(0, now - c.view.beliefT))} ago)`;
      setText(c.age, beliefAge);
      for (const b of c.buttons) b.disabled = gone;
      c.el.classList.toggle("is-confirming", this.control.pending?.proposalId === c.view.id);
    }
    this.updateFlashes(state, nowMs);
    this.updateResult(nowMs);
  }

  private updateFlashes(state: ConsoleState, nowMs: number): void {
    const recent = state.resolved.filter((r) => nowMs - r.atMs < FLASH_MS);
    const key = recent.map((r) => `${r.id}:${r.status}`).join(",");
    if (key === this.flashKey) return;
    this.flashKey = key;
    this.flashes.replaceChildren(...recent.slice().reverse().map((r) => h("li", { class: `proposal-resolved is-${r.status}`,
      "data-testid": "proposal-resolved", "data-id": r.id, "data-status": r.status, "data-by": r.by ?? "" },
    `${r.id} (${r.kind}) ${resolutionText(r)}`)));
  }

  private updateResult(nowMs: number): void {
    const r = this.control.result;
    const show = r !== null && r.scope === "proposal" && nowMs - r.atMs < RESULT_MS;
    this.result.hidden = !show;
    if (!show || r === null) return;
    setAttrs(this.result, { "data-ok": String(r.ok) });
    this.result.classList.toggle("is-bad", !r.ok);
    setText(this.result, `${r.title}: ${r.ok ? r.stage ?? "done" : "refused"}${r.reason ? ` — ${r.reason}` : ""}`);
  }
}
