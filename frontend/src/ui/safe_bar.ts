/**
 * STOP (hold position) and RETURN (to the moving boat): always on screen for an operator while a UAV is known,
 * whatever else is open. One confirming tap each: the first tap arms the button for a few seconds
 * ("tap again"), the second sends. They are the safe actions; the server allows them whatever the battery, and
 * they are never disabled while another request is on its way.
 */
import type { UavControl } from "../control/uav_control";
import { h, setAttrs, setText } from "./dom";

export class SafeBar {
  readonly el: HTMLElement;
  private readonly stop: HTMLButtonElement;
  private readonly rtl: HTMLButtonElement;

  constructor(private readonly control: UavControl) {
    const mk = (action: "stop" | "rtl", testid: string) => {
      const b = h("button", { type: "button", class: `btn safe-button safe-${action}`, "data-testid": testid,
        "data-armed": "false" });
      b.addEventListener("click", () => control.safeTap(action, b.dataset.armed === "true"));
      return b;
    };
    this.stop = mk("stop", "uav-stop");
    this.rtl = mk("rtl", "uav-rtl");
    this.el = h("div", { class: "safe-bar", "data-testid": "safe-bar", role: "group", "aria-label": "Safe UAV actions",
      hidden: true }, this.stop, this.rtl);
  }

  update(hasUav: boolean): void {
    const show = hasUav && this.control.canCommand;
    this.el.hidden = !show;
    if (!show) return;
    const armed = this.control.safeArmed?.action ?? null;
    setText(this.stop, armed === "stop" ? "Tap again: STOP" : "STOP");
    setText(this.rtl, armed === "rtl" ? "Tap again: RETURN" : "RETURN");
    setAttrs(this.stop, { "data-armed": String(armed === "stop"), title: "Hold position (brake) where the UAV is" });
    setAttrs(this.rtl, { "data-armed": String(armed === "rtl"), title: "Return to the boat and land" });
  }
}
