import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { addEvents, countUpTo, emptyRecording, frameAt, proposalsAt, uavAt } from "../src/replay/frame";
import { Playback } from "../src/replay/player";
import { nearestBelief } from "../src/replay/pick";
import { parseReplayHash, replayHash } from "../src/replay/route";
import { marksNear, marksOf, nearestMark, parseTimeline, rowOf, rows, snapshotAt, tOf, xOf } from "../src/replay/timeline_model";
import { changedSettings, parseCatalogue } from "../src/replay/whatif_panel";
import { parseRun, whatIfTitle } from "../src/replay/whatif_runner";
import { parseBeliefs } from "../src/state/parse";
import type { BeliefSnapshot, LoggedEvent } from "../src/state/types";

const fix = (seq: number, t: number, lat: number): LoggedEvent =>
  ({ seq, type: "boat_fix", t, payload: { type: "boat_fix", t, lat, lon: -61.5, heading_deg: 90 } });
const batch = (seq: number, t: number): LoggedEvent => ({ seq, type: "acoustic_aoa_batch", t, payload: {
  type: "acoustic_aoa_batch", t, array: { lat: 15.6, lon: -61.5, heading_deg: 90 },
  detections: [{ t, angle_deg: 40, std_deg: 2, amplitude_db: 130 }] } });

describe("replay frame", () => {
  const rec = addEvents(emptyRecording(), [fix(1, 100, 15.60), batch(2, 105), fix(3, 110, 15.61), batch(4, 800),
    fix(5, 900, 15.62),
    { seq: 6, type: "uav_telemetry", t: 120, payload: { t: 120, lat: 15.6, lon: -61.5, battery_pct: 90, mode: null } },
    { seq: 7, type: "uav_telemetry", t: 130, payload: { t: 130, lat: 15.7, lon: -61.4, mode: "GUIDED" } },
    { seq: 8, type: "proposal", t: 200, payload: { id: "p1", kind: "takeoff", expires_t: 260 } },
    { seq: 9, type: "proposal", t: 300, payload: { id: "p2", kind: "takeoff", expires_t: 400 } },
    { seq: 10, type: "proposal_resolution", t: 320, payload: { id: "p2", status: "approved" } }]);

  it("keeps what was logged up to t, in the live windows", () => {
    const s = frameAt(rec, { encounter: "e", t: 110, beliefs: null, nowMs: 5 });
    assert.equal(s.boat?.lat, 15.61);
    assert.deepEqual(s.boatTrack.map((p) => p[0]), [100, 110]);
    assert.deepEqual(s.acoustic.map((b) => b.t), [105]);
    assert.equal(s.serverTime, 110);
    assert.equal(s.encounter?.name, "e");
    const later = frameAt(rec, { encounter: "e", t: 850, beliefs: null, nowMs: 5 });
    assert.deepEqual(later.acoustic.map((b) => b.t), [800], "bearings older than 10 min are gone, as live");
    assert.equal(frameAt(rec, { encounter: "e", t: 50, beliefs: null, nowMs: 5 }).boat, null);
  });

  it("merges UAV telemetry (newest non-null wins) and never shows a snapshot from the future", () => {
    assert.equal(uavAt(rec, 119), null);
    assert.deepEqual(uavAt(rec, 130), { t: 130, lat: 15.7, lon: -61.4, battery_pct: 90, mode: "GUIDED" });
    const snap = { ...(parseBeliefs({ t: 500, beliefs: [] }) as BeliefSnapshot) };
    assert.equal(frameAt(rec, { encounter: "e", t: 499, beliefs: snap, nowMs: 0 }).beliefs, null);
    assert.equal(frameAt(rec, { encounter: "e", t: 500, beliefs: snap, nowMs: 0 }).beliefs, snap);
  });

  it("shows proposals pending at t: not expired, not resolved", () => {
    const ids = (t: number) => proposalsAt(rec.proposals, rec.resolvedAt, t).map((p) => p.id);
    assert.deepEqual(ids(199), []);
    assert.deepEqual(ids(200), ["p1"]);
    assert.deepEqual(ids(260), []);
    assert.deepEqual(ids(310), ["p2"]);
    assert.deepEqual(ids(320), []);
  });

  it("stays sorted when pages arrive out of time order", () => {
    const r = addEvents(emptyRecording(), [fix(3, 30, 1), fix(1, 10, 2)]);
    addEvents(r, [fix(4, 20, 3)]);
    assert.deepEqual(r.boat.map((b) => b.t), [10, 20, 30]);
    assert.equal(r.nextSeq, 4);
    assert.equal(countUpTo(r.boat, 20, (b) => b.t), 2);
  });
});

describe("replay playback", () => {
  it("advances at speed x wall time, stops at the end, restarts from the start", () => {
    const p = new Playback(1000, 1100, 1000);
    p.setSpeed(60);
    assert.equal(p.tick(1000), 1000, "paused: no movement");
    p.play();
    assert.equal(p.tick(1000), 1060);
    assert.equal(p.tick(1000), 1100);
    assert.equal(p.playing, false);
    p.play();
    assert.equal(p.t, 1000);
    assert.throws(() => p.setSpeed(0.5), RangeError);
    assert.throws(() => p.setSpeed(61), RangeError);
    assert.equal(p.seek(5000), 1100);
    assert.equal(p.seek(Number.NaN), 1000);
    p.setRange(1000, 1200);
    assert.equal(p.seek(1150), 1150);
  });
});

describe("replay timeline", () => {
  const tl = parseTimeline({ encounter: "e", t_min: 0, t_max: 100, marks: [
    { t: 50, seq: 5, kind: "proposal", belief: "b1", label: "proposal" },
    { t: 10, seq: 2, kind: "status", belief: "b1", label: "b1: created" },
    { t: 30, seq: 3, kind: "status", belief: "b2", label: "b2: created" },
    { t: "bad" }], beliefs: [{ id: "b2", first_t: 30, last_t: 40 }, { id: "b1", first_t: 10, last_t: 60 }],
    snapshots: [[10, 2], [20, 4], [20, 6], [40, 9], ["x", 1]] });

  it("parses defensively and sorts marks by time", () => {
    assert.deepEqual(tl.marks.map((m) => m.t), [10, 30, 50]);
    assert.equal(tl.snapshots.length, 4);
  });

  it("finds the snapshot in force at t (the latest at or before)", () => {
    assert.equal(snapshotAt(tl.snapshots, 9), null);
    assert.deepEqual(snapshotAt(tl.snapshots, 10), [10, 2]);
    assert.deepEqual(snapshotAt(tl.snapshots, 25), [20, 6], "two at the same t: the later one, as live");
    assert.deepEqual(snapshotAt(tl.snapshots, 1e9), [40, 9]);
  });

  it("lays out rows per group and maps time to x and back", () => {
    assert.deepEqual(rows(tl.marks, tl.beliefs), ["decisions", "b1", "b2"]);
    assert.equal(rowOf(tl.marks[2]), "decisions", "a proposal about b1 sits in the decisions row");
    assert.equal(xOf(25, 0, 100, 400), 100);
    assert.equal(tOf(100, 0, 100, 400), 25);
    assert.equal(tOf(-5, 0, 100, 400), 0);
    assert.equal(nearestMark(tl.marks, "b2", 121, 0, 100, 400, 5)?.seq, 3);
    assert.equal(nearestMark(tl.marks, "b2", 140, 0, 100, 400, 5), null);
    // every mark a tap reaches, nearest first: the choice offered when they sit a few px apart
    const close = [{ t: 50, seq: 1, kind: "proposal", belief: null, label: "p" },
      { t: 51, seq: 2, kind: "resolution", belief: null, label: "a" },
      { t: 49.5, seq: 3, kind: "command", belief: null, label: "c" },
      { t: 60, seq: 4, kind: "command", belief: null, label: "far" }];
    assert.deepEqual(marksNear(close, "decisions", 200, 0, 100, 400, 6).map((m) => m.seq), [1, 3, 2]);
    assert.deepEqual(marksNear(close, "b2", 200, 0, 100, 400, 6), []);
    assert.deepEqual(marksOf(tl.marks, "b1").map((m) => m.seq), [2, 5]);
  });

  it("picks the group under the pointer", () => {
    const pts = [{ x: 10, y: 10, belief: "a" }, { x: 40, y: 10, belief: "b" }];
    assert.equal(nearestBelief(pts, 35, 12, 24), "b");
    assert.equal(nearestBelief(pts, 100, 100, 24), null);
  });
});

describe("replay route and what-if", () => {
  it("reads and writes #replay URLs", () => {
    assert.deepEqual(parseReplayHash("#replay"), { encounter: null, t: null });
    assert.deepEqual(parseReplayHash(replayHash("demo 1/x", 1709215260.25)), { encounter: "demo 1/x", t: 1709215260.3 });
    assert.deepEqual(parseReplayHash("#replay?e=a&t=zz"), { encounter: "a", t: null });
    assert.equal(parseReplayHash("#other"), null);
    assert.equal(parseReplayHash(""), null);
  });

  it("sends only the settings that differ from the server's", () => {
    const cat = parseCatalogue({ sections: { estimator: [
      { name: "delta_silent_s", value: 60, type: "float", unit: "s", doc: "", bounds: {} },
      { name: "max_groups", value: 3, type: "int", unit: "", doc: "", bounds: {} }], planner: [{ bad: 1 }] } });
    assert.equal(cat.planner.length, 0);
    assert.deepEqual(changedSettings(cat, { "estimator.delta_silent_s": "120", "estimator.max_groups": "3" }),
      { estimator: { delta_silent_s: 120 } });
    assert.deepEqual(changedSettings(cat, { "estimator.delta_silent_s": " " }), {});
  });

  it("parses run summaries and titles them", () => {
    assert.equal(parseRun({ status: "done" }), null);
    const r = parseRun({ id: "w1", status: "done", progress: 1, wall_s: 2.5, planner: false,
      changed: { estimator: { range_prior_m: 2000 } }, marks: [], snapshots: [[1, 1]], counts: { snapshots: 1 } });
    assert.ok(r);
    assert.equal(r.counts.snapshots, 1);
    assert.equal(whatIfTitle(r), "What-if: estimator.range_prior_m = 2000 (no planner)");
    assert.equal(whatIfTitle({ changed: {}, planner: true }), "What-if: same settings");
  });
});
