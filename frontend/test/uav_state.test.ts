import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { activeTarget, commandSummaries, latestRefusal } from "../src/state/commands";
import { proposalView, resolutionText, revision, revisionText, secondsLeft } from "../src/state/proposals";
import { initialState, reduce } from "../src/state/reducer";
import { serverNow } from "../src/state/selectors";
import type { CommandRecord, ConsoleState, EventMessage, ServerMessage, SnapshotMessage } from "../src/state/types";
import {
  allowedActions, flightLeftText, formatFlightTime, linkState, offDeckM, reachRadiusM, reserveS, returnWarning, uavView, vehicleKey,
} from "../src/state/uav";

const T0 = 1_797_222_384;

function snapshot(seq: number, state: Record<string, unknown> = {}, serverTime = T0): SnapshotMessage {
  return { type: "snapshot", seq, server_time: serverTime, state: { encounter: { name: "demo", started_t: T0 }, ...state } };
}

function ev(seq: number, type: string, t: number, payload: Record<string, unknown>, serverTime = t): EventMessage {
  return { type: "event", seq, server_time: serverTime, event: { seq, type, t, payload } };
}

/** Apply messages at 100 ms client steps from 1000 ms. */
function run(msgs: ServerMessage[], start: ConsoleState = initialState(), stepMs = 100): ConsoleState {
  return msgs.reduce((s, m, i) => reduce(s, m, 1000 + i * stepMs), start);
}

const DECK = { type: "uav_telemetry", source: "mavlink", lat: 15.2759, lon: -61.4088, alt_m: 0, heading_deg: 0,
  battery_pct: 100, remaining_flight_s: 900, mode: "STABILIZE", armed: false, landed: "on_ground", link: "ok" };

function telemetry(seq: number, t: number, extra: Record<string, unknown>): EventMessage {
  return ev(seq, "uav_telemetry", t, { ...DECK, t, ...extra });
}

function proposal(id: string, created: number, extra: Record<string, unknown> = {}): Record<string, unknown> {
  return {
    id, kind: "takeoff", action: "takeoff", commands: [{ kind: "takeoff", alt_m: 30 }, { kind: "goto" }],
    target_lat: 15.277, target_lon: -61.4156, group_id: "g1", candidate: 1, reason: "takeoff g1#1: E[T]=7 s",
    expected_time_to_rendezvous_s: 6.5, belief: { t: created - 10, seq: 7 }, reserve_s: 120,
    alternatives: [
      { action: "wait", expected_time_to_rendezvous_s: 16.5, p_rendezvous: 1, chosen: false },
      { action: "takeoff", group_id: "g1", candidate: 1, expected_time_to_rendezvous_s: 6.5, p_rendezvous: 1,
        round_trip_s: 83.5, chosen: true },
    ],
    created_t: created, expires_t: created + 30, status: "pending", ...extra,
  };
}

describe("UAV telemetry", () => {
  it("a snapshot's uav is the vehicle on the deck: takeoff, STOP and RETURN allowed, no go-to", () => {
    const s = run([snapshot(1, { uav: { ...DECK, t: T0 } })]);
    const v = uavView(s.uav);
    assert.equal(v?.airborne, false);
    assert.equal(v?.battery_pct, 100);
    assert.equal(linkState(s, 1000), "ok");
    assert.deepEqual(allowedActions(v, "ok"), ["takeoff", "stop", "rtl"]);
  });

  it("airborne: go-to, orbit and land instead of takeoff; the track grows only in the air", () => {
    const s = run([snapshot(1, { uav: { ...DECK, t: T0 } }),
      telemetry(2, T0 + 1, {}),
      telemetry(3, T0 + 2, { mode: "GUIDED", armed: true, landed: "taking_off", alt_m: 5 }),
      telemetry(4, T0 + 3, { mode: "GUIDED", armed: true, landed: "in_air", alt_m: 30, lat: 15.2769 }),
      telemetry(5, T0 + 3.5, { mode: "GUIDED", armed: true, landed: "in_air", alt_m: 30, lat: 15.2769 })]);
    const v = uavView(s.uav);
    assert.equal(v?.airborne, true);
    assert.equal(v?.alt_m, 30);
    assert.deepEqual(allowedActions(v, "ok"), ["goto", "orbit", "land", "stop", "rtl"]);
    assert.deepEqual(s.uavTrack.map((p) => p[0]), [T0 + 2, T0 + 3], "no point on the deck, none for a hover < 5 s");
  });

  it("link lost: only STOP and RETURN; silence on the tablet's clock counts as a link problem", () => {
    const s = run([snapshot(1, { uav: { ...DECK, t: T0 } }), telemetry(2, T0 + 1, { link: "lost" })]);
    assert.equal(linkState(s, 1200), "lost");
    assert.deepEqual(allowedActions(uavView(s.uav), "lost"), ["stop", "rtl"]);
    const ok = run([snapshot(1, { uav: { ...DECK, t: T0 } })]);
    assert.equal(linkState(ok, 3900), "ok");
    assert.equal(linkState(ok, 4100), "silent");
    assert.equal(linkState(initialState(), 0), "none");
    assert.deepEqual(allowedActions(null, "none"), []);
  });

  it("the vehicle key changes with mode, armed, link and landed state, not with position or battery", () => {
    const a = uavView({ ...DECK });
    const b = uavView({ ...DECK, lat: 15.3, battery_pct: 50, alt_m: 0.2 });
    assert.equal(vehicleKey(a, "ok"), vehicleKey(b, "ok"));
    for (const change of [{ mode: "GUIDED" }, { armed: true }, { landed: "taking_off" }]) {
      assert.notEqual(vehicleKey(uavView({ ...DECK, ...change }), "ok"), vehicleKey(a, "ok"), JSON.stringify(change));
    }
    assert.notEqual(vehicleKey(a, "lost"), vehicleKey(a, "ok"));
  });

  it("reach = (remaining - reserve) / 2 x cruise, never negative; the reserve comes from a proposal if any", () => {
    assert.equal(reachRadiusM(900, 120, 10), 3900);
    assert.equal(reachRadiusM(100, 120, 10), 0);
    assert.equal(reachRadiusM(null), null);
    assert.equal(reserveS(initialState()), 120);
    assert.equal(reserveS({ ...initialState(), proposals: [proposal("p", T0, { reserve_s: 150 })] }), 150);
    assert.equal(formatFlightTime(725), "12:05");
    assert.equal(formatFlightTime(3725), "1 h 02 min");
  });

  const BOAT = { t: T0, lat: DECK.lat, lon: DECK.lon, heading_deg: 0, cog_deg: null, sog_mps: null };
  /** A point `m` metres north of the deck. */
  const north = (m: number): number => DECK.lat + m / 111_195;

  it("a UAV grounded more than 100 m from the boat is down off the deck; on the deck or in the air it is not", () => {
    const onDeck = { ...initialState(), boat: BOAT, uav: { ...DECK } };
    assert.equal(offDeckM(onDeck), null);
    assert.equal(offDeckM({ ...onDeck, uav: { ...DECK, lat: north(60) } }), null);  // GPS error, a long deck
    const atSea = offDeckM({ ...onDeck, uav: { ...DECK, lat: north(2400) } });
    assert.ok(atSea !== null && Math.abs(atSea - 2400) < 5, String(atSea));
    assert.equal(offDeckM({ ...onDeck, uav: { ...DECK, lat: north(2400), alt_m: 30, landed: "in_air" } }), null);
    assert.equal(offDeckM({ ...onDeck, boat: null }), null);
    // the dive clocks' UAV line: flight left on the deck and in the air, not for a UAV down at sea
    assert.equal(flightLeftText(onDeck), "· UAV flight left 15:00");
    assert.equal(flightLeftText({ ...onDeck, uav: { ...DECK, lat: north(2400) } }),
      "· UAV down at sea 2.4 km from the boat");
    assert.equal(flightLeftText({ ...onDeck, uav: null }), "");
  });

  it("the return warning comes a minute before the way back (cruise + descent + reserve) eats the flight left", () => {
    const air = { ...DECK, lat: north(3000), alt_m: 30, landed: "in_air", mode: "CIRCLE" };
    const base = { ...initialState(), boat: BOAT };
    // 3000 m / 10 m/s + 30 m / 1.5 m/s + 120 s reserve = 440 s needed
    assert.equal(returnWarning({ ...base, uav: { ...air, remaining_flight_s: 501 } }), null);
    const w = returnWarning({ ...base, uav: { ...air, remaining_flight_s: 499 } });
    assert.ok(w !== null && Math.abs(w.needS - 440) < 1 && w.leftS === 499, JSON.stringify(w));
    assert.equal(returnWarning({ ...base, uav: { ...air, remaining_flight_s: 100, mode: "RTL" } }), null);
    assert.equal(returnWarning({ ...base, uav: { ...air, remaining_flight_s: 100, mode: "AUTO.LAND" } }), null);
    assert.equal(returnWarning({ ...base, uav: { ...DECK, remaining_flight_s: 100 } }), null);  // on the deck
  });
});

describe("commands, modes and autonomy", () => {
  const rec = (seq: number, id: string, kind: string, stage: string, extra: Record<string, unknown> = {}) =>
    ev(seq, "uav_command", T0 + seq, { type: "uav_command", t: T0 + seq, command_id: id, kind, origin: "operator",
      stage, reason: null, params: {}, ...extra });

  it("one summary per command (its outcome), set_home left out; the newest refusal is the banner", () => {
    const s = run([snapshot(1, { commands: [{ t: T0, command_id: "h1", kind: "set_home", origin: "autonomy",
      stage: "acked", params: { final: "yes" } }] }),
    rec(2, "c1", "takeoff", "checked"), rec(3, "c1", "takeoff", "sent", { params: { step: "arm" } }),
    rec(4, "c1", "takeoff", "acked", { params: { final: "yes" } }),
    rec(5, "c2", "goto", "refused", { reason: "would eat into the battery reserve" })]);
    assert.equal(s.commands.length, 4, "set_home is not kept: a few a minute would crowd out the flight commands");
    const flood = Array.from({ length: 100 }, (_, i) => rec(10 + i, `h${i}`, "set_home", "acked"));
    assert.equal(run(flood, s).commands.length, 4, "after 100 set_home the takeoff and the refusal are still listed");
    const sum = commandSummaries(s.commands);
    assert.deepEqual(sum.map((c) => [c.command_id, c.stage, c.done]), [["c2", "refused", true], ["c1", "acked", true]]);
    assert.equal(latestRefusal(s.commands)?.reason, "would eat into the battery reserve");
    const later = run([rec(6, "c3", "stop", "checked"), rec(7, "c3", "stop", "acked", { params: { final: "yes" } })], s);
    assert.equal(latestRefusal(later.commands), null, "a later success clears the banner");
  });

  it("modes from the snapshot, set_mode and suspension from operator actions", () => {
    const s = run([snapshot(1, { modes: { takeoff: "approve", target: "manual", return: "approve" } })]);
    assert.deepEqual(s.modes, { takeoff: "approve", target: "manual", return: "approve" });
    const act = (seq: number, action: string, detail: Record<string, unknown>) =>
      ev(seq, "operator_action", T0 + seq, { type: "operator_action", t: T0 + seq, role: "operator", action, detail });
    const a = run([act(2, "set_mode", { kind: "takeoff", mode: "autonomous" }), act(3, "set_mode", { kind: "x", mode: "y" }),
      act(4, "autonomy_suspended", { from: "GUIDED", to: "LOITER" })], s);
    assert.equal(a.modes?.takeoff, "autonomous");
    assert.equal(a.autonomySuspended?.to, "LOITER");
    const b = run([act(5, "autonomy_resumed", {})], a);
    assert.equal(b.autonomySuspended, null);
    const c = reduce(b, { type: "modes", modes: { return: "manual" }, suspended: null }, 5000);
    assert.equal(c.modes?.return, "manual");
    assert.equal(c.modes?.takeoff, "autonomous");
  });

  it("the reserve guard's return is kept for the flight, and from a snapshot, until the UAV is on the ground", () => {
    const act = ev(3, "operator_action", T0 + 3, { type: "operator_action", t: T0 + 3, role: "system",
      action: "safety_return", detail: { reason: "357 s of flight left", home_s: 227, left_s: 357 } });
    const flying = run([telemetry(2, T0 + 2, { landed: "in_air", alt_m: 30 }), act,
      telemetry(4, T0 + 4, { landed: "in_air", alt_m: 30, mode: "BRAKE" })]);
    assert.equal(flying.safetyReturn?.reason, "357 s of flight left");
    assert.equal(run([telemetry(5, T0 + 5, { landed: "on_ground" })], flying).safetyReturn, null);
    assert.equal(run([snapshot(1, { safety_return: { t: T0, reason: "x" } })]).safetyReturn?.reason, "x");
    assert.equal(run([snapshot(1)]).safetyReturn, null);
  });
});

describe("proposals", () => {
  it("a snapshot drops pending proposals whose expiry the server clock has passed", () => {
    const s = run([snapshot(1, { proposals: [proposal("old", T0 - 100), proposal("live", T0 - 5)] })]);
    assert.deepEqual(s.proposals.map((p) => p.id), ["live"]);
    assert.deepEqual(s.resolved, []);
  });

  it("resolution by someone else: gone from the queue, flashed with who approved, then forgotten", () => {
    const s = run([snapshot(1), ev(2, "proposal", T0 + 1, proposal("p1", T0 + 1)),
      ev(3, "proposal_resolution", T0 + 2, { id: "p1", status: "approved", resolved_by: "operator", t: T0 + 2 })]);
    assert.deepEqual(s.proposals, []);
    assert.equal(s.resolved.length, 1);
    assert.equal(resolutionText(s.resolved[0]), "approved by operator");
    const later = reduce(s, { type: "heartbeat", seq: 3, server_time: T0 + 3 }, 1000 + 16_000);
    assert.deepEqual(later.resolved, []);
  });

  it("supersedes retires the older proposal; expiry by the server clock flashes 'expired'", () => {
    const s = run([snapshot(1), ev(2, "proposal", T0 + 1, proposal("p1", T0 + 1)),
      ev(3, "proposal", T0 + 11, proposal("p2", T0 + 11, { supersedes: "p1" }))]);
    assert.deepEqual(s.proposals.map((p) => p.id), ["p2"]);
    assert.equal(resolutionText(s.resolved[0]), "superseded by p2");
    const e = reduce(s, { type: "heartbeat", seq: 3, server_time: T0 + 41 }, 2000);
    assert.deepEqual(e.proposals, []);
    assert.deepEqual(e.resolved.map((r) => [r.id, r.status]), [["p1", "superseded"], ["p2", "expired"]]);
  });

  it("a proposal the server withdrew (moot) leaves the queue with the server's reason", () => {
    const s = run([snapshot(1), ev(2, "proposal", T0 + 1, proposal("p1", T0 + 1)),
      ev(3, "proposal_resolution", T0 + 2, { id: "p1", status: "withdrawn", resolved_by: "system",
        note: "the UAV is on the ground", t: T0 + 2 })]);
    assert.deepEqual(s.proposals, []);
    assert.equal(resolutionText(s.resolved[0]), "withdrawn: the UAV is on the ground");
  });

  it("a 409 from the server drops the proposal with that status", () => {
    const s = run([snapshot(1), ev(2, "proposal", T0 + 1, proposal("p1", T0 + 1))]);
    const g = reduce(s, { type: "proposal_gone", id: "p1", status: "approved", by: "operator" }, 3000);
    assert.deepEqual(g.proposals, []);
    assert.equal(resolutionText(g.resolved[0]), "approved by operator");
  });

  it("the queue's view: alternatives with their expected time, the snapshot time and the countdown", () => {
    const v = proposalView(proposal("p1", T0));
    assert.ok(v);
    assert.equal(v.label, "g1#1");
    assert.deepEqual(v.commands, ["takeoff", "goto"]);
    assert.deepEqual(v.alternatives.map((a) => [a.action, a.label, a.expectedS, a.chosen]),
      [["wait", "", 16.5, false], ["takeoff", "g1#1", 6.5, true]]);
    assert.equal(v.beliefT, T0 - 10);
    assert.equal(secondsLeft(v, T0 + 12), 18);
    assert.equal(secondsLeft(v, null), null);
    assert.equal(proposalView({ kind: "x" }), null);
  });

  it("a proposal superseding one says what it revises: the same target moved, or a change of plan", () => {
    const v1 = proposalView(proposal("p1", T0, { kind: "target", action: "goto" }));
    const moved = proposalView(proposal("p2", T0 + 40, { kind: "target", action: "goto", supersedes: "p1",
      target_lat: 15.277 + 120 / 111_195 }));
    assert.ok(v1 && moved);
    assert.equal(moved.supersedes, "p1");
    const r = revision(moved, v1);
    assert.ok(r && r.sameTarget && r.movedM !== null && Math.abs(r.movedM - 120) < 0.5, JSON.stringify(r));
    assert.equal(revisionText(r, v1), "revises p1: the target moved 120 m");
    const other = proposalView(proposal("p3", T0 + 40, { kind: "target", action: "goto", supersedes: "p1",
      group_id: "g2", candidate: 0 }));
    assert.ok(other);
    const r3 = revision(other, v1);
    assert.ok(r3 && !r3.sameTarget);
    assert.equal(revisionText(r3, v1), "replaces p1 (target · goto → g1#1)");
    assert.equal(revision(other, moved), null, "p3 does not supersede p2");
  });
});

describe("server clock rate", () => {
  it("a demo replaying at 10x is measured as 10 server seconds per client second", () => {
    let s = run([snapshot(1, {}, T0)]);
    for (let i = 1; i <= 10; i++) s = reduce(s, { type: "heartbeat", seq: 1, server_time: T0 + 10 * i }, 1000 + 1000 * i);
    assert.ok(Math.abs(s.clockRate - 10) < 1e-9, `rate ${s.clockRate}`);
    assert.ok(Math.abs((serverNow(s, 11_500) ?? 0) - (T0 + 105)) < 1e-6);
  });

  it("live (1x, with jitter) stays at 1", () => {
    let s = run([snapshot(1, {}, T0)]);
    for (let i = 1; i <= 10; i++) s = reduce(s, { type: "heartbeat", seq: 1, server_time: T0 + i + (i % 2) * 0.03 }, 1000 + 1000 * i);
    assert.equal(s.clockRate, 1);
  });
});

describe("activeTarget", () => {
  const rec = (t: number, id: string, kind: string, stage: string, final: boolean, lat: number | null = null,
    lon: number | null = null, radiusM: number | null = null): CommandRecord =>
    ({ t, command_id: id, kind, origin: "operator", stage, reason: null, final, step: null, lat, lon, radiusM });
  const goto = [rec(10, "c1", "goto", "checked", false, 15.3, -61.4), rec(11, "c1", "goto", "acked", true, 15.3, -61.4)];

  it("is the point of the newest acknowledged go-to or orbit while the UAV flies on it", () => {
    assert.deepEqual(activeTarget(goto, true, "GUIDED"), { kind: "goto", lat: 15.3, lon: -61.4, radiusM: null, origin: "operator" });
    const orbit = [...goto, rec(20, "c2", "orbit", "checked", false, 15.31, -61.41, 40), rec(21, "c2", "orbit", "acked", true)];
    assert.deepEqual(activeTarget(orbit, true, "CIRCLE"), { kind: "orbit", lat: 15.31, lon: -61.41, radiusM: 40, origin: "operator" });
  });

  it("is gone on the ground, after a STOP or RTL, after a refusal left the older one, and under a pilot", () => {
    assert.equal(activeTarget(goto, false, "GUIDED"), null);
    assert.equal(activeTarget([...goto, rec(30, "c3", "rtl", "acked", true)], true, "RTL"), null);
    assert.equal(activeTarget([...goto, rec(30, "c3", "stop", "acked", true)], true, "BRAKE"), null);
    assert.equal(activeTarget(goto, true, "LOITER"), null);
    assert.equal(activeTarget(goto, true, "RTL"), null);
    const refused = [...goto, rec(40, "c4", "goto", "refused", false, 15.5, -61.4)];
    assert.deepEqual(activeTarget(refused, true, "GUIDED")?.lat, 15.3);
    assert.equal(activeTarget([rec(5, "s", "set_home", "acked", true, 1, 2)], true, "GUIDED"), null);
  });
});
