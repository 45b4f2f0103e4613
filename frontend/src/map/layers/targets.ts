/**
 * Where the UAV is flying and may be sent: the point of the go-to or orbit it is flying now (data-testid=
 * "active-target", a solid line; see state/commands.ts activeTarget), each pending proposal's target
 * (data-testid="proposal-target", data-id; a dashed line: not approved) and the target of the action awaiting
 * confirmation (data-testid="command-target"; an orbit also shows its circle), each with a line from the UAV (or
 * the boat) to it.
 */
import L from "leaflet";
import type { ConfirmSpec } from "../../control/confirm";
import { activeTarget } from "../../state/commands";
import { proposalView } from "../../state/proposals";
import { uavView } from "../../state/uav";
import { escapeHtml } from "../../ui/dom";
import type { MapLayer, RenderContext, Renderers } from "../layer";

function crossIcon(testid: string, rawId: string, rawLabel: string, cls: string): L.DivIcon {
  const id = escapeHtml(rawId), label = escapeHtml(rawLabel);
  return L.divIcon({ className: "target-icon", iconSize: [36, 36], iconAnchor: [18, 18],
    html: `<div class="target-marker ${cls}" data-testid="${testid}" data-id="${id}" role="img" aria-label="${label}">
      <svg viewBox="0 0 36 36" width="36" height="36"><circle cx="18" cy="18" r="11"/><path d="M18 1v10M18 25v10M1 18h10M25 18h10"/></svg>
      <span>${label}</span></div>` });
}

export class TargetsLayer implements MapLayer {
  readonly id = "targets";
  readonly label = "UAV targets";
  readonly defaultOn = true;
  readonly layer = L.layerGroup();
  private key = "";
  private n = 0;

  constructor(private readonly renderers: Renderers, private readonly pending: () => ConfirmSpec | null) {}

  update(ctx: RenderContext): void {
    const props = ctx.state.proposals.map(proposalView).filter((p) => p !== null && p.targetLat !== null && p.targetLon !== null);
    const p = this.pending();
    const v = uavView(ctx.state.uav);
    const from: L.LatLngTuple | null = v !== null && v.lat !== null && v.lon !== null ? ctx.ll(v.lat, v.lon)
      : ctx.state.boat ? ctx.ll(ctx.state.boat.lat, ctx.state.boat.lon) : null;
    const active = activeTarget(ctx.state.commands, v?.airborne ?? false, v?.mode ?? null);
    const key = JSON.stringify([props.map((q) => q?.id), p?.target ?? null, p?.title ?? "", from ? [from[0].toFixed(4), from[1].toFixed(4)] : null,
      active, ctx.palette.version, ctx.refLon]);
    if (key === this.key) return;
    this.key = key;
    this.layer.clearLayers();
    this.n = 0;
    const line = (to: L.LatLngTuple, dash: string) => {
      if (from) {
        L.polyline([from, to], { renderer: this.renderers.data, interactive: false, color: ctx.palette.target, weight: 2,
          opacity: 0.85, dashArray: dash }).addTo(this.layer);
      }
    };
    for (const q of props) {
      if (q === null || q.targetLat === null || q.targetLon === null) continue;
      const to = ctx.ll(q.targetLat, q.targetLon);
      line(to, "4 6");
      L.marker(to, { interactive: false, keyboard: false, zIndexOffset: 1500,
        icon: crossIcon("proposal-target", q.id, `${q.kind} ${q.label}`.trim(), "is-proposal") }).addTo(this.layer);
      this.n++;
    }
    if (active) {
      const to = ctx.ll(active.lat, active.lon);
      line(to, "");
      if (active.radiusM) {
        L.circle(to, { radius: active.radiusM, renderer: this.renderers.data, interactive: false, fill: false,
          color: ctx.palette.target, weight: 2, opacity: 0.85 }).addTo(this.layer);
      }
      L.marker(to, { interactive: false, keyboard: false, zIndexOffset: 1550,
        icon: crossIcon("active-target", active.kind, active.kind === "orbit" ? "orbiting" : "flying to", "is-active") })
        .addTo(this.layer);
      this.n++;
    }
    if (p?.target) {
      const to = ctx.ll(p.target.lat, p.target.lon);
      line(to, "");
      if (p.target.radiusM) {
        L.circle(to, { radius: p.target.radiusM, renderer: this.renderers.data, interactive: false, fill: false,
          color: ctx.palette.target, weight: 2 }).addTo(this.layer);
      }
      L.marker(to, { interactive: false, keyboard: false, zIndexOffset: 1600,
        icon: crossIcon("command-target", p.action, p.action, "is-command") }).addTo(this.layer);
      this.n++;
    }
  }

  count(): number {
    return this.n;
  }
}
