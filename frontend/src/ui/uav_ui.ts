/**
 * The UAV part of one logged-in session: the controller (what the operator is about to do) and its panels -
 * the dock cards (UAV, approvals, decisions) and the overlays on the map (banners, STOP / RETURN, confirm bar,
 * candidate sheet). Built per session because the controls depend on the token's role.
 */
import { UavControl } from "../control/uav_control";
import type { Store } from "../state/store";
import type { ConsoleState } from "../state/types";
import { ApprovalQueue } from "./approval_queue";
import { Banners } from "./banners";
import { CandidateSheet } from "./candidate_sheet";
import { ConfirmBar } from "./confirm_bar";
import { ModesPanel } from "./modes_panel";
import { SafeBar } from "./safe_bar";
import { UavPanel } from "./uav_panel";

export class UavUi {
  readonly control: UavControl;
  private readonly uav: UavPanel;
  private readonly queue: ApprovalQueue;
  private readonly modes: ModesPanel;
  private readonly banners: Banners;
  private readonly safe: SafeBar;
  private readonly confirm: ConfirmBar;
  private readonly sheet: CandidateSheet;
  private readonly mounted: HTMLElement[];

  constructor(store: Store, token: string, role: string, stage: HTMLElement, dock: HTMLElement,
    private readonly mapEl: HTMLElement) {
    this.control = new UavControl(store, token, role);
    this.uav = new UavPanel(this.control);
    this.queue = new ApprovalQueue(this.control);
    this.modes = new ModesPanel(this.control);
    this.banners = new Banners(this.control);
    this.safe = new SafeBar(this.control);
    this.confirm = new ConfirmBar(this.control);
    this.sheet = new CandidateSheet(this.control);
    // Approvals first: a proposal lives seconds (its card is short when the queue is empty).
    this.mounted = [this.queue.el, this.uav.el, this.modes.el];
    dock.append(...this.mounted);
    // Read-only roles get no command controls at all (not merely hidden ones).
    const overlays = this.control.canCommand ? [this.banners.el, this.safe.el, this.confirm.el, this.sheet.el]
      : [this.banners.el, this.sheet.el];
    stage.append(...overlays);
    this.mounted.push(...overlays);
    document.body.dataset.canCommand = String(this.control.canCommand);
  }

  /** The overlays that must stay on screen whatever view is shown (STOP/RETURN for commanding roles, the
   * autonomy banners), so a replay can lend them a place; `stage` takes them back. */
  alwaysOnScreen(): HTMLElement[] {
    return this.control.canCommand ? [this.banners.el, this.safe.el] : [this.banners.el];
  }

  update(state: ConsoleState, now: number | null, nowMs: number): void {
    this.control.tick(state);
    this.uav.update(state, nowMs);
    this.queue.update(state, now, nowMs);
    this.modes.update(state, nowMs);
    this.banners.update(state, nowMs);
    this.safe.update(state.uav !== null);
    this.confirm.update(nowMs);
    this.sheet.update(state, nowMs);
    this.mapEl.classList.toggle("is-picking", this.control.pick !== null);
  }

  destroy(): void {
    this.control.cancel(null);
    for (const el of this.mounted) el.remove();
    this.mapEl.classList.remove("is-picking");
  }
}
