/**
 * The what-if form: the estimator / dive-model / planner settings a what-if may change (from GET
 * /api/v1/whatif/settings, current values filled in), the most useful ones first, every other one under "All
 * settings"; "Run" sends only the fields that differ from the server's values. Status and 422 reasons shown.
 */
import { h, setAttrs, setText } from "../ui/dom";
import type { WhatIfBody } from "./api";

export interface SettingField {
  name: string;
  value: number | boolean;
  type: string;
  unit: string;
  doc: string;
  bounds: Record<string, number>;
}

export const FEATURED: Record<string, string[]> = {
  estimator: ["delta_silent_s", "range_prior_m", "range_prior_log_sd", "max_groups", "surfacing_probability",
    "gate_deg", "n_particles"],
  dive_model: ["dive_mean_s", "dive_sd_s", "surface_mean_s"],
  planner: ["flight_time_s", "reserve_s", "speed_mps"],
};

/** The catalogue document as section -> fields (defensive). */
export function parseCatalogue(v: unknown): Record<string, SettingField[]> {
  const secs = typeof v === "object" && v !== null ? (v as { sections?: unknown }).sections : null;
  const out: Record<string, SettingField[]> = {};
  if (typeof secs !== "object" || secs === null) return out;
  for (const [name, rows] of Object.entries(secs as Record<string, unknown>)) {
    if (!Array.isArray(rows)) continue;
    out[name] = rows.filter((r): r is SettingField => typeof r === "object" && r !== null
      && typeof (r as SettingField).name === "string" && ["number", "boolean"].includes(typeof (r as SettingField).value));
  }
  return out;
}

/** The changed fields: section -> field -> new value (inputs equal to the current value are left out). */
export function changedSettings(cat: Record<string, SettingField[]>, values: Record<string, string>):
  Record<string, Record<string, number>> {
  const out: Record<string, Record<string, number>> = {};
  for (const [sec, fields] of Object.entries(cat)) {
    for (const f of fields) {
      const raw = values[`${sec}.${f.name}`];
      if (raw === undefined || raw.trim() === "" || typeof f.value !== "number") continue;
      const x = Number(raw);
      if (x === f.value) continue;
      (out[sec] ??= {})[f.name] = Number.isFinite(x) ? x : NaN;
    }
  }
  return out;
}

export class WhatIfPanel {
  readonly el: HTMLElement;
  private readonly form: HTMLFormElement;
  private readonly status: HTMLElement;
  private readonly error: HTMLElement;
  private readonly planner: HTMLInputElement;
  private readonly runBtn: HTMLButtonElement;
  private cat: Record<string, SettingField[]> = {};
  private readonly inputs = new Map<string, HTMLInputElement>();

  constructor(onRun: (body: WhatIfBody) => void, onClose: () => void) {
    // novalidate: the server checks the bounds (incl. exclusive ones) and says which setting is wrong
    this.form = h("form", { class: "whatif-form", novalidate: true });
    this.planner = h("input", { type: "checkbox", "data-testid": "whatif-planner", checked: true });
    this.runBtn = h("button", { type: "submit", class: "btn btn-primary", "data-testid": "whatif-run" }, "Run what-if");
    this.status = h("div", { class: "whatif-status", "data-testid": "whatif-status", "data-state": "idle",
      role: "status" }, "Change a setting, then run: the encounter's inputs go through the estimator again.");
    this.error = h("div", { class: "whatif-error", "data-testid": "whatif-error", hidden: true, role: "alert" });
    const close = h("button", { type: "button", class: "btn", "data-testid": "whatif-close" }, "Hide");
    close.addEventListener("click", onClose);
    this.form.addEventListener("submit", (e) => {
      e.preventDefault();
      const values: Record<string, string> = {};
      for (const [k, el] of this.inputs) values[k] = el.value;
      onRun({ settings: changedSettings(this.cat, values), planner: this.planner.checked });
    });
    this.el = h("aside", { class: "whatif-panel", "data-testid": "whatif-panel", "aria-label": "What-if settings" },
      h("div", { class: "whatif-head" }, h("h2", {}, "What-if"), close), this.form, this.status, this.error);
  }

  setCatalogue(cat: Record<string, SettingField[]>): void {
    this.cat = cat;
    this.inputs.clear();
    const featured: HTMLElement[] = [];
    const rest: HTMLElement[] = [];
    for (const [sec, fields] of Object.entries(cat)) {
      for (const f of fields) {
        if (typeof f.value !== "number") continue;
        (FEATURED[sec]?.includes(f.name) ? featured : rest).push(this.field(sec, f));
      }
    }
    const more = h("details", { class: "whatif-more" }, h("summary", {}, `All settings (${rest.length} more)`), ...rest);
    const plannerRow = h("label", { class: "whatif-check" }, this.planner, "Re-run the planner too (slower)");
    this.form.replaceChildren(...featured, more, plannerRow, this.runBtn);
  }

  private field(sec: string, f: SettingField): HTMLElement {
    const b = f.bounds ?? {};
    const input = h("input", { type: "number", step: f.type === "int" ? "1" : "any", value: String(f.value),
      min: b.ge ?? b.gt ?? null, max: b.le ?? b.lt ?? null, "data-testid": `whatif-field-${sec}-${f.name}`,
      "data-current": String(f.value), inputmode: "decimal", "aria-label": `${sec}.${f.name}` });
    this.inputs.set(`${sec}.${f.name}`, input);
    return h("label", { class: "whatif-field", title: f.doc },
      h("span", { class: "whatif-name" }, `${sec === "estimator" ? "" : `${sec.replace("_", " ")} · `}${f.name}`),
      input, h("span", { class: "whatif-unit" }, f.unit));
  }

  /** Set a field's input (tests, links). */
  set(sec: string, name: string, value: number): void {
    const el = this.inputs.get(`${sec}.${name}`);
    if (el) el.value = String(value);
  }

  setStatus(state: string, text: string, runId = ""): void {
    setAttrs(this.status, { "data-state": state, "data-run": runId });
    setText(this.status, text);
    this.runBtn.disabled = state === "running" || state === "queued";
  }

  setError(message: string | null): void {
    this.error.hidden = message === null;
    setText(this.error, message ?? "");
    if (message !== null) this.setStatus("error", "The what-if did not start.");
  }
}
