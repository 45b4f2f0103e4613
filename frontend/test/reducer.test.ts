import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { initialState, reduce, resyncRequested } from "../src/state/reducer";
import type { ConsoleState, EventMessage, ServerMessage, SnapshotMessage } from "../src/state/types";
import { DEFAULT_LIMITS } from "../src/state/types";

const T0 = 1_709_215_260;

function snapshot(seq: number, extra: Record<string, unknown> = {}): SnapshotMessage {
  return {
    type: "snapshot", seq, server_time: T0 + 20,
    state: {
      encounter: { name: "demo-trace0", started_t: T0 - 100 },
      boat_track: [[T0 - 10, -61.53, 15.62], [T0, -61.5289, 15.6214]],
      boat: { t: T0, lat: 15.6214, lon: -61.5289, heading_deg: 203, cog_deg: null, sog_mps: 2.5 },
      acoustic: [{ seq: 3, t: T0, array: { lat: 15.62, lon: -61.53, heading_deg: 203 },
        bearings: [[274.3, 131.7, 2.2, 132], [10, 20, null, null]] }],
      beliefs: null, uav: null, proposals: [], advice: null,
      health: { status: "ok", last_seq: seq, rejected: { total: 2, by_source: { udp_acoustic: 2 }, by_reason: {} },
        uptime_s: 10, encounter: "demo-trace0" },
      ...extra,
    },
  };
}

function ev(seq: number, type: string, t: number, payload: Record<string, unknown>): EventMessage {
  return { type: "event", seq, server_time: t + 1, event: { seq, type, t, payload } };
}

function fix(seq: number, t: number, lat = 15.6, lon = -61.5): EventMessage {
  return ev(seq, "boat_fix", t, { type: "boat_fix", source: "gps", t, lat, lon, heading_deg: 90, cog_deg: null,
    sog_mps: null });
}

function run(msgs: ServerMessage[], start: ConsoleState = initialState()): ConsoleState {
  return msgs.reduce((s, m, i) => reduce(s, m, 1000 + i), start);
}

describe("snapshot", () => {
  it("replaces the state and records seq, server_time and receipt time", () => {
    const s = reduce(initialState(), snapshot(7), 5000);
    assert.equal(s.lastSeq, 7);
    assert.equal(s.serverTime, T0 + 20);
    assert.equal(s.receivedAtMs, 5000);
    assert.equal(s.encounter?.name, "demo-trace0");
    assert.equal(s.boatTrack.length, 2);
    assert.equal(s.boat?.heading_deg, 203);
    assert.equal(s.acoustic.length, 1);
    assert.deepEqual(s.acoustic[0].bearings[0], [274.3, 131.7, 2.2, 132]);
    assert.equal(s.beliefs, null);
    assert.equal(s.health?.rejected.total, 2);
    assert.equal(s.snapshots, 1);
  });

  it("a later snapshot drops everything applied before it", () => {
    const s = run([snapshot(7), fix(8, T0 + 1), fix(9, T0 + 2), snapshot(20)]);
    assert.equal(s.lastSeq, 20);
    assert.equal(s.boatTrack.length, 2);
    assert.equal(s.snapshots, 2);
    assert.equal(s.eventsApplied, 2);
  });

  it("knows whether the server's reserve guard sends the UAV home (on unless the safety settings say off)", () => {
    assert.equal(reduce(initialState(), snapshot(7), 0).autoReturn, true);
    assert.equal(reduce(initialState(), snapshot(7, { safety: { reserve_s: 120, auto_return: true } }), 0).autoReturn, true);
    assert.equal(reduce(initialState(), snapshot(7, { safety: { reserve_s: 120, auto_return: false } }), 0).autoReturn, false);
  });

  it("survives a malformed state", () => {
    const s = reduce(initialState(), { type: "snapshot", seq: 1, server_time: T0, state: { boat_track: "x",
      acoustic: [null, { seq: "a" }], boat: { lat: "n" }, beliefs: 3 } as unknown as Record<string, unknown> }, 0);
    assert.equal(s.lastSeq, 1);
    assert.deepEqual(s.boatTrack, []);
    assert.deepEqual(s.acoustic, []);
    assert.equal(s.boat, null);
    assert.equal(s.beliefs, null);
  });
});

describe("events", () => {
  it("boat_fix appends to the track and moves the boat", () => {
    const s = run([snapshot(7), fix(8, T0 + 1, 15.63, -61.52)]);
    assert.equal(s.boatTrack.length, 3);
    assert.deepEqual(s.boatTrack[2], [T0 + 1, -61.52, 15.63]);
    assert.equal(s.boat?.lat, 15.63);
    assert.equal(s.lastSeq, 8);
  });

  it("an older fix goes into the track in time order but does not move the boat back", () => {
    const s = run([snapshot(7), fix(8, T0 - 5, 15.1, -61.1)]);
    assert.deepEqual(s.boatTrack.map((p) => p[0]), [T0 - 10, T0 - 5, T0]);
    assert.equal(s.boat?.lat, 15.6214);
  });

  it("ignores an event it already applied (replay overlap)", () => {
    const s = run([snapshot(7), fix(8, T0 + 1), fix(8, T0 + 1), fix(5, T0 + 2)]);
    assert.equal(s.boatTrack.length, 3);
    assert.equal(s.eventsApplied, 1);
  });

  it("acoustic_aoa_batch becomes a fan of mirror pairs heading +- angle, wrapped to [0, 360)", () => {
    const s = run([snapshot(7), ev(8, "acoustic_aoa_batch", T0 + 10, {
      type: "acoustic_aoa_batch", source: "pamguard-1", t: T0 + 10,
      array: { lat: 15.62, lon: -61.53, heading_deg: 350 },
      detections: [{ t: T0 + 9, angle_deg: 30, std_deg: 2.2, amplitude_db: 132 }, { t: T0 + 8, angle_deg: 0 },
        { t: T0 + 8, angle_deg: "bad" }],
    })]);
    const batch = s.acoustic[s.acoustic.length - 1];
    assert.equal(batch.seq, 8);
    assert.equal(batch.bearings.length, 2);
    assert.deepEqual(batch.bearings[0], [20, 320, 2.2, 132]);
    assert.deepEqual(batch.bearings[1], [350, 350, null, null]);
  });

  it("belief_snapshot replaces the beliefs, also when wrapped in a decision event", () => {
    const beliefs = { t: T0 + 30, beliefs: [{ id: "g1", status: "vocal", candidates: [
      { lon: -61.54, lat: 15.64, weight: 0.8, sd_m: 140 }, { lon: -61.50, lat: 15.60, weight: 0.2, sd_m: 200 }] }] };
    const a = run([snapshot(7), ev(8, "belief_snapshot", T0 + 30, beliefs)]);
    assert.equal(a.beliefs?.beliefs[0].candidates.length, 2);
    assert.deepEqual(a.beliefs?.beliefs[0].particles, []);
    const b = run([snapshot(7), ev(8, "decision", T0 + 30, { type: "decision", t: T0 + 30, kind: "belief_snapshot",
      payload: beliefs })]);
    assert.equal(b.beliefs?.beliefs[0].id, "g1");
    assert.equal(b.beliefs?.t, T0 + 30);
  });

  it("reads particles given as triples or objects", () => {
    const s = run([snapshot(7), ev(8, "belief_snapshot", T0, { t: T0, beliefs: [{ id: "g1", status: "silent",
      candidates: [], particles: [[-61.5, 15.6, 0.1], { lon: -61.4, lat: 15.5, weight: 0.3 }, ["x"]] }] })]);
    assert.deepEqual(s.beliefs?.beliefs[0].particles, [[-61.5, 15.6, 0.1], [-61.4, 15.5, 0.3]]);
  });

  it("uav_telemetry merges; proposals are added, replaced by id and dropped when resolved", () => {
    const s = run([snapshot(7),
      ev(8, "uav_telemetry", T0, { lat: 15.6, battery_pct: 90 }),
      ev(9, "uav_telemetry", T0 + 1, { battery_pct: 80, lat: null }),
      ev(10, "proposal", T0 + 1, { id: "p1", status: "pending", kind: "takeoff" }),
      ev(11, "proposal", T0 + 1, { id: "p2", status: "pending", kind: "goto" }),
      ev(12, "proposal", T0 + 2, { id: "p1", status: "approved" })]);
    assert.deepEqual(s.uav, { lat: 15.6, battery_pct: 80 });
    assert.deepEqual(s.proposals.map((p) => p.id), ["p2"]);
    const r = run([ev(13, "proposal_resolution", T0 + 3, { id: "p2", status: "rejected", by: "operator" })], s);
    assert.deepEqual(r.proposals, []);
    const same = run([ev(14, "proposal_resolution", T0 + 3, { id: "nope", status: "approved" })], r);
    assert.equal(same.proposals, r.proposals);
  });

  it("unknown event types change nothing but the seq", () => {
    const before = run([snapshot(7)]);
    const after = reduce(before, ev(8, "vhf_pulse", T0, { freq_mhz: 148.7 }), 2000);
    assert.equal(after.lastSeq, 8);
    assert.equal(after.boatTrack, before.boatTrack);
    assert.equal(after.acoustic, before.acoustic);
  });

  it("a seq gap is counted and asks for a resync; the next snapshot clears it", () => {
    const s = run([snapshot(7), fix(8, T0 + 1), fix(11, T0 + 2)]);
    assert.equal(s.gaps, 1);
    assert.equal(s.needsResync, true);
    assert.equal(s.lastSeq, 11);
    assert.equal(resyncRequested(s).needsResync, false);
    assert.equal(run([snapshot(30)], s).needsResync, false);
  });

  it("goes by the publication seq: an input logged before the previous input's emissions is not dropped", () => {
    // as the hub delivers a burst: batch (log 1), its belief snapshot (log 3), the next batch (log 2), ...
    const batch = (hub: number, log: number, t: number): EventMessage => ({
      type: "event", seq: hub, server_time: t + 1, event: { seq: log, type: "acoustic_aoa_batch", t, payload: {
        type: "acoustic_aoa_batch", source: "pamguard-1", t, array: { lat: 15.4, lon: -61.5, heading_deg: 203 },
        detections: [{ t: t - 1, angle_deg: 60, std_deg: 2, amplitude_db: 130 }] } },
    });
    const beliefs = (hub: number, log: number, t: number): EventMessage => ({
      type: "event", seq: hub, server_time: t + 1, event: { seq: log, type: "belief_snapshot", t,
        payload: { t, beliefs: [], clusters: [] } },
    });
    const s = run([snapshot(0, { acoustic: [] }), batch(1, 1, T0), beliefs(2, 3, T0), batch(3, 2, T0 + 0.01),
      beliefs(4, 5, T0 + 0.01), batch(5, 4, T0 + 0.02)]);
    assert.deepEqual(s.acoustic.map((b) => b.seq), [1, 2, 4]);
    assert.equal(s.gaps, 0);
    assert.equal(s.needsResync, false);
    assert.equal(s.lastSeq, 5);
  });

  it("events before any snapshot are applied (a since_seq replay) without a gap", () => {
    const start = { ...initialState(), lastSeq: -1 };
    const s = run([fix(40, T0), fix(41, T0 + 1)], start);
    assert.equal(s.gaps, 0);
    assert.equal(s.boatTrack.length, 2);
  });
});

describe("heartbeat, health, retention", () => {
  it("heartbeat moves the server clock, not the applied seq", () => {
    const s = reduce(run([snapshot(7)]), { type: "heartbeat", seq: 12, server_time: T0 + 99 }, 9000);
    assert.equal(s.serverTime, T0 + 99);
    assert.equal(s.receivedAtMs, 9000);
    assert.equal(s.lastSeq, 7);
    assert.equal(s.serverSeq, 12);
  });

  it("health action replaces health", () => {
    const s = reduce(initialState(), { type: "health", health: { status: "ok", last_seq: 3,
      rejected: { total: 5, by_source: { nmea: 5 }, by_reason: { checksum: 5 } } } }, 0);
    assert.equal(s.health?.rejected.by_source.nmea, 5);
  });

  it("keeps 2 h of track and 10 min of acoustic batches, relative to the newest data", () => {
    let s = run([snapshot(0, { boat_track: [], acoustic: [] })]);
    let seq = 1;
    for (let t = 0; t <= 3 * 3600; t += 60) s = reduce(s, fix(seq++, T0 + t), seq);
    const span = s.boatTrack[s.boatTrack.length - 1][0] - s.boatTrack[0][0];
    assert.ok(span <= DEFAULT_LIMITS.trackWindowS, `track spans ${span} s`);
    assert.equal(s.boatTrack.length, 121);
    for (let t = 0; t <= 1800; t += 10) {
      s = reduce(s, ev(seq++, "acoustic_aoa_batch", T0 + t, { t: T0 + t,
        array: { lat: 15, lon: -61, heading_deg: 0 }, detections: [{ t: T0 + t, angle_deg: 45 }] }), seq);
    }
    assert.equal(s.acoustic.length, 61);
    assert.equal(s.acoustic[0].t, T0 + 1200);
  });
});
