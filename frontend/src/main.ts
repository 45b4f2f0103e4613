/** Console entry point: theme, login, then a ConsoleSession on the map. */
import { AuthError, clearToken, loadToken, saveToken, whoami } from "./net/api";
import { ConsoleSession, type ConsoleParts } from "./console";
import { MapView } from "./map/map_view";
import { parseReplayHash } from "./replay/route";
import { ReplayView } from "./replay/replay_view";
import { h } from "./ui/dom";
import { HealthBadge } from "./ui/health_badge";
import { LayerPanel } from "./ui/layer_panel";
import { LoginView, type LoginResult } from "./ui/login";
import { StatusBar } from "./ui/status_bar";
import { initTheme, toggleTheme } from "./ui/theme";

/** Default view before the boat is known: around Dominica. */
const INITIAL_BOUNDS: [[number, number], [number, number]] = [[14.9, -61.9], [16.0, -60.9]];

class App {
  private session: ConsoleSession | null = null;
  private parts: ConsoleParts | null = null;
  private replay: ReplayView | null = null;
  private token: string | null = null;
  private readonly shell = h("main", { class: "console", "data-testid": "console", hidden: true });
  private readonly replayRoot = h("div", { class: "replay-root", hidden: true });
  /** Over the replay: the live STOP/RETURN, autonomy banners and a count of pending live approvals. */
  private readonly liveStrip = h("div", { class: "replay-live", "data-testid": "replay-live" });
  private readonly livePending = h("button", { type: "button", class: "btn replay-live-pending",
    "data-testid": "replay-live-pending", hidden: true });
  private stopPending: (() => void) | null = null;
  private readonly login = new LoginView((r) => this.enter(r));

  constructor(root: HTMLElement) {
    root.append(this.login.el, this.shell, this.replayRoot);
    window.addEventListener("hashchange", () => this.route());
  }

  /** Build the map and panels the first time the console is shown (Leaflet needs a visible container). */
  private build(): ConsoleParts {
    const mapEl = h("div", { id: "map", class: "map", "data-testid": "map" });
    const stage = h("div", { class: "stage" }, mapEl);
    const dock = h("aside", { class: "dock", "data-testid": "dock", "aria-label": "UAV, approvals and decisions" });
    this.shell.append(h("div", { class: "workspace" }, stage, dock));
    const control = () => this.session?.uav.control ?? null;
    const map = new MapView(mapEl, {
      initialBounds: INITIAL_BOUNDS, boatZoom: 13,
      onMapClick: (lat, lon) => control()?.picked(lat, lon),
      onCandidate: (b, i, c) => control()?.candidateTapped({ beliefId: b.id, status: b.status, index: i, lat: c.lat,
        lon: c.lon, weight: c.weight, sdM: c.sd_m }),
      pending: () => control()?.pending ?? null,
      nowMs: () => performance.now(),
      holdStill: () => { const c = control(); return c !== null && (c.pick !== null || c.pending !== null); },
      onFollow: (on) => bar.setFollowing(on),
    });
    // Read-only hook for the browser tests: where a position is on the page, and the candidates drawn.
    (window as unknown as { rendezvousDebug: unknown }).rendezvousDebug = {
      toPage: (lat: number, lon: number) => map.toPage(lat, lon),
      candidates: () => (this.session?.store.get().beliefs?.beliefs ?? []).flatMap((b) =>
        b.candidates.map((c, i) => ({ belief: b.id, index: i, lat: c.lat, lon: c.lon, weight: c.weight }))),
      beliefsT: () => this.session?.store.get().beliefs?.t ?? null,
      boatTrack: () => this.session?.store.get().boatTrack ?? [],
    };
    const badge = new HealthBadge();
    const panel = new LayerPanel(map.layers, (id, on) => map.setVisible(id, on));
    const bar = new StatusBar({
      centre: () => { map.centreOnBoat(); },
      theme: () => { toggleTheme(); map.restyle(); },
      layers: () => panel.toggleOpen(),
      logout: () => this.logout(null),
    });
    bar.right.prepend(badge.el);
    const replay = h("button", { type: "button", class: "btn", "data-testid": "replay-open",
      title: "Replay a past encounter", "aria-label": "Replay a past encounter" }, "Replay");
    replay.addEventListener("click", () => { location.hash = "#replay"; });
    bar.right.prepend(replay);
    this.shell.prepend(bar.el);
    stage.append(panel.el);
    void map.loadBasemap();
    return { map, bar, panel, badge, stage, dock };
  }

  enter(r: LoginResult): void {
    saveToken(r.token);
    this.login.hide();
    this.shell.hidden = false;
    document.body.dataset.view = "console";
    document.body.dataset.role = r.role;
    this.parts ??= this.build();
    this.parts.bar.setRole(r.role);
    this.parts.map.map.invalidateSize();
    this.session?.stop();
    this.session = new ConsoleSession(this.parts, { token: r.token, role: r.role, onAuthLost: (m) => this.logout(m) });
    this.session.start();
    this.token = r.token;
    this.route();
  }

  /** #replay[?e=..&t=..] shows the replay view over the live console (which keeps running); anything else, live. */
  private route(): void {
    if (this.session === null || this.token === null) return;
    const want = parseReplayHash(location.hash);
    if (want !== null) {
      this.shell.hidden = true;
      this.replayRoot.hidden = false;
      document.body.dataset.view = "replay";
      if (this.replay === null) {
        this.replay = new ReplayView(this.replayRoot, { token: this.token, encounter: want.encounter, t: want.t,
          liveEncounter: () => this.session?.store.get().health?.encounter ?? this.session?.store.get().encounter?.name
            ?? null,
          onLive: () => this.toLive(),
          onAuthLost: (m) => this.logout(m) });
        this.replay.start();
      }
      this.lendLiveControls();
      requestAnimationFrame(() => this.replay?.invalidate());
      return;
    }
    this.returnLiveControls();
    this.closeReplay();
    this.replayRoot.hidden = true;
    this.shell.hidden = false;
    document.body.dataset.view = "console";
    this.parts?.map.map.invalidateSize();
  }

  /** STOP/RETURN and the autonomy banner stay on screen during a replay, with the live pending approvals. */
  private lendLiveControls(): void {
    const session = this.session;
    if (session === null) return;
    this.liveStrip.replaceChildren(...session.uav.alwaysOnScreen(), this.livePending);
    // over the maps' bottom-left corner, where the live console keeps STOP/RETURN
    const host = this.replayRoot.querySelector(".replay-maps") ?? this.replayRoot;
    if (this.liveStrip.parentElement !== host) host.append(this.liveStrip);
    this.livePending.onclick = () => this.toLive();
    const show = () => {
      const n = session.store.get().proposals.length;
      this.livePending.hidden = n === 0;
      this.livePending.textContent = `${n} live approval${n === 1 ? "" : "s"} pending · back to live`;
      this.livePending.dataset.count = String(n);
    };
    this.stopPending?.();
    this.stopPending = session.store.subscribe(show);
    show();
  }

  private returnLiveControls(): void {
    this.stopPending?.();
    this.stopPending = null;
    const session = this.session;
    if (session !== null && this.parts !== null) this.parts.stage.append(...session.uav.alwaysOnScreen());
    this.liveStrip.replaceChildren();
  }

  /** Back to the live console. The replay is stopped first: a render it still had queued would write its
   * `#replay?..` URL back (history.replaceState) before the hashchange is handled, and the view would stay. */
  private toLive(): void {
    this.closeReplay();
    location.hash = "";
    this.route();
  }

  private closeReplay(): void {
    this.replay?.stop();
    this.replay = null;
  }

  logout(message: string | null): void {
    this.returnLiveControls();
    this.closeReplay();
    this.replayRoot.hidden = true;
    this.token = null;
    this.session?.stop();
    this.session = null;
    clearToken();
    this.shell.hidden = true;
    document.body.dataset.view = "login";
    this.login.show(message);
  }

  /** Resume with the token saved in this tab, if it is still valid. */
  resume(): void {
    const saved = loadToken();
    if (!saved) { this.logout(null); return; }
    whoami(saved).then((role) => this.enter({ token: saved, role }),
      (err) => this.logout(err instanceof AuthError ? err.message : (err as Error).message));
  }
}

initTheme();
new App(document.getElementById("app") ?? document.body).resume();
