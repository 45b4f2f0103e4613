import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { arm, CANCEL_TEXT, cancelText, check, CONFIRM_TTL_MS, secondsToExpiry, type ConfirmSpec } from "../src/control/confirm";
import { UavControl } from "../src/control/uav_control";
import { Store } from "../src/state/store";
import type { SnapshotMessage } from "../src/state/types";

const SPEC: ConfirmSpec = { action: "takeoff", title: "Take off", detail: "", method: "hold", assumedKey: "STABILIZE|false|ok|on_ground" };

describe("confirm-to-act", () => {
  it("stands until it expires (8 s), counting down in whole seconds", () => {
    const p = arm(SPEC, 1000);
    assert.equal(p.expiresMs, 1000 + CONFIRM_TTL_MS);
    assert.equal(check(p, 1000 + CONFIRM_TTL_MS - 1, SPEC.assumedKey as string, new Set()), "armed");
    assert.equal(check(p, 1000 + CONFIRM_TTL_MS, SPEC.assumedKey as string, new Set()), "expired");
    assert.equal(secondsToExpiry(p, 1000), 8);
    assert.equal(secondsToExpiry(p, 8500), 1);
    assert.equal(secondsToExpiry(p, 99_999), 0);
  });

  it("is cancelled when the vehicle state it assumed changes, or its proposal left the queue", () => {
    const p = arm(SPEC, 0);
    assert.equal(check(p, 10, "GUIDED|true|ok|on_ground", new Set()), "changed");
    const free = arm({ ...SPEC, assumedKey: null }, 0);
    assert.equal(check(free, 10, "anything", new Set()), "armed");
    const approve = arm({ ...SPEC, action: "approve", proposalId: "p1" }, 0);
    assert.equal(check(approve, 10, SPEC.assumedKey as string, new Set(["p1"])), "armed");
    assert.equal(check(approve, 10, SPEC.assumedKey as string, new Set(["p2"])), "gone");
  });

  it("an approval whose proposal was superseded names the new one", () => {
    const approve = arm({ ...SPEC, action: "approve", proposalId: "p1" }, 0);
    const superseded = [{ id: "p1", kind: "target", action: "goto", status: "superseded", by: "p2", atMs: 5 }];
    assert.equal(cancelText("gone", approve, superseded),
      "p1 was superseded by p2: nothing was sent. Check the new one and approve again.");
    assert.equal(cancelText("gone", approve, [{ ...superseded[0], status: "approved", by: "operator" }]),
      CANCEL_TEXT.gone);
    assert.equal(cancelText("expired", approve, superseded), CANCEL_TEXT.expired);
    assert.equal(cancelText("gone", approve, [{ ...superseded[0], status: "withdrawn", by: "system",
      note: "the UAV is on the ground" }]), "p1 was withdrawn (the UAV is on the ground): nothing was sent.");
  });
});

describe("UavControl", () => {
  const T0 = 1_797_222_384;
  const deck = { type: "uav_telemetry", t: T0, lat: 15.27, lon: -61.4, alt_m: 0, mode: "STABILIZE", armed: false,
    landed: "on_ground", link: "ok", battery_pct: 100, remaining_flight_s: 900 };
  const snap = (uav: Record<string, unknown>): SnapshotMessage => ({ type: "snapshot", seq: 1, server_time: T0,
    state: { encounter: { name: "demo", started_t: T0 }, uav } });

  function setup(role: string): { store: Store; control: UavControl; clock: { ms: number } } {
    const clock = { ms: 1000 };
    const store = new Store(() => clock.ms);
    store.dispatch(snap(deck));
    return { store, control: new UavControl(store, "tok", role), clock };
  }

  it("an observer can arm nothing", () => {
    const { control } = setup("observer");
    control.request("takeoff");
    control.safeTap("stop");
    assert.equal(control.pending, null);
    assert.equal(control.safeArmed, null);
  });

  it("a takeoff confirmation is dropped, unsent, when the mode changes under it or when it lapses", () => {
    const { store, control, clock } = setup("operator");
    control.request("takeoff");
    assert.equal(control.pending?.action, "takeoff");
    store.dispatch({ type: "event", seq: 2, server_time: T0 + 1, event: { seq: 2, type: "uav_telemetry", t: T0 + 1,
      payload: { ...deck, t: T0 + 1, mode: "LOITER" } } });
    assert.equal(control.tick(store.get()), true);
    assert.equal(control.pending, null);
    assert.match(control.cancelled?.text ?? "", /state changed/);
    control.request("takeoff");
    clock.ms += CONFIRM_TTL_MS;
    store.dispatch({ type: "heartbeat", seq: 2, server_time: T0 + 9 }); // telemetry fresh enough: not "silent"
    control.tick(store.get());
    assert.equal(control.pending, null);
    assert.match(control.cancelled?.text ?? "", /nothing was sent/);
  });

  it("go-to waits for a point; STOP needs a second tap within the window", () => {
    const { store, control, clock } = setup("operator");
    const pending = () => control.pending; // read afresh (no narrowing across calls)
    control.request("goto");
    assert.equal(control.pick, "goto");
    assert.equal(control.pending, null);
    control.picked(15.28, -61.41);
    assert.equal(pending()?.action, "goto");
    assert.deepEqual(pending()?.target, { lat: 15.28, lon: -61.41 });
    control.safeTap("stop");
    assert.equal(control.pending, null, "STOP drops any other pending confirmation");
    assert.equal(control.safeArmed?.action, "stop");
    clock.ms += 6000;
    control.tick(store.get());
    assert.equal(control.safeArmed, null, "the second-tap window lapsed");
  });

  it("a second tap on a STOP still shown armed sends it, even just after the window closed", async () => {
    const { control, clock } = setup("operator");
    const posted: string[] = [];
    const real = globalThis.fetch;
    globalThis.fetch = (async (url: string, init?: RequestInit) => {
      posted.push(`${url} ${String(init?.body)}`);
      return new Response(JSON.stringify({ accepted: true, stage: "acked", command_id: "c1", kind: "stop" }),
        { status: 200, headers: { "Content-Type": "application/json" } });
    }) as typeof fetch;
    try {
      control.safeTap("stop");
      clock.ms += 5200; // past SAFE_TTL_MS, before a redraw showed the lapse
      control.safeTap("stop", false);
      assert.equal(control.safeArmed?.action, "stop", "a tap on a button shown unarmed arms it again, sends nothing");
      assert.deepEqual(posted, []);
      clock.ms += 5200;
      control.safeTap("stop", true);
      assert.equal(control.safeArmed, null);
      await new Promise((r) => setTimeout(r, 0));
      assert.equal(posted.length, 1);
      assert.match(posted[0], /api\/v1\/uav\/commands .*"kind":"stop"/);
    } finally {
      globalThis.fetch = real;
    }
  });
});

describe("REST answers", () => {
  it("a refusal's reason comes from the 409 detail, whatever its shape", async () => {
    const { readDetail } = await import("../src/net/commands");
    assert.deepEqual(readDetail(409, { detail: { accepted: false, stage: "refused", reason: "UAV link is lost" } }),
      { stage: "refused", reason: "UAV link is lost", by: null });
    assert.deepEqual(readDetail(409, { detail: { reason: "proposal is approved", by: "operator" } }),
      { stage: null, reason: "proposal is approved", by: "operator" });
    assert.equal(readDetail(404, { detail: "no proposal 'x'" }).reason, "no proposal 'x'");
    assert.equal(readDetail(422, { detail: [{ loc: ["body", "lat"] }] }).reason, "invalid request (422)");
    assert.match(readDetail(403, null).reason ?? "", /403/);
  });
});
