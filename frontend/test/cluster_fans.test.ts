import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { destination } from "../src/geo/geodesy";
import {
  angleDiff, CLUSTER_HOLD_S, clusterFans, DEFAULT_CLUSTER_FANS, holdClusters, initialBearing, realSide,
} from "../src/state/cluster_fans";
import { parseBeliefs } from "../src/state/parse";
import { initialState, reduce } from "../src/state/reducer";
import type { Belief, Cluster } from "../src/state/types";

const ARRAY = { lat: 15.3, lon: -61.4, heading_deg: 200 };

function cluster(b1: number, b2: number, belief: string | null, t = 1000, std: number | null = 4): Cluster {
  return { t, bearings: [b1, b2], axis_deg: 70, std_deg: std, amplitude_db: null, n: 5, belief, array: ARRAY };
}

function belief(id: string, cands: [number, number, number][], resolved: boolean | null): Belief {
  return { id, status: "vocal", resolved, status_since_t: 900, last_match_t: 995, particles: [],
    candidates: cands.map(([lat, lon, weight]) => ({ lat, lon, weight, sd_m: 100 })) };
}

describe("cluster fans geometry", () => {
  it("initialBearing and angleDiff are compass-correct", () => {
    const [la, lo] = destination(15.3, -61.4, 130, 2000);
    assert.ok(Math.abs(initialBearing(15.3, -61.4, la, lo) - 130) < 0.01);
    assert.ok(Math.abs(initialBearing(15.3, -61.4, 15.31, -61.4) - 0) < 1e-6);
    assert.equal(angleDiff(350, 10), 20);
    assert.equal(angleDiff(10, 350), 20);
    assert.equal(angleDiff(90, 270), 180);
  });

  it("a resolved belief's side is the bearing nearer its candidate, the mirror is the ghost", () => {
    // candidate 3 km away at bearing 270: the pair (270, 130) has its real side first
    const [la, lo] = destination(ARRAY.lat, ARRAY.lon, 272, 3000);
    const b = belief("g1", [[la, lo, 1]], true);
    assert.equal(realSide(cluster(270, 130, "g1"), b), 0);
    assert.equal(realSide(cluster(130, 270, "g1"), b), 1);
    // unresolved (two candidates, flag false): no side
    const [la2, lo2] = destination(ARRAY.lat, ARRAY.lon, 128, 3000);
    assert.equal(realSide(cluster(270, 130, "g1"), belief("g1", [[la, lo, 0.6], [la2, lo2, 0.4]], false)), null);
    // no server flag: one candidate means resolved
    assert.equal(realSide(cluster(270, 130, "g1"), belief("g1", [[la, lo, 1]], null)), 0);
  });

  it("draws two fans per cluster with roles, belief colours, lengths to the candidate and fading", () => {
    const [la, lo] = destination(ARRAY.lat, ARRAY.lon, 270, 3000);
    const snap = { t: 1000, beliefs: [belief("g1", [[la, lo, 1]], true)],
      clusters: [cluster(270, 130, "g1", 1000, 4), cluster(40, 0, null, 1000, null)] };
    const fans = clusterFans(snap, 1000);
    assert.equal(fans.length, 4);
    assert.deepEqual(fans.map((f) => f.role), ["real", "ghost", "pair", "pair"]);
    assert.deepEqual(fans.map((f) => f.belief), ["g1", "g1", null, null]);
    assert.equal(fans[0].status, "vocal");
    assert.ok(Math.abs(fans[0].lengthM - 3000 * DEFAULT_CLUSTER_FANS.overshoot) < 1, String(fans[0].lengthM));
    assert.equal(fans[2].lengthM, DEFAULT_CLUSTER_FANS.defaultLengthM);
    assert.equal(fans[0].halfWidthDeg, 4);
    assert.equal(fans[2].halfWidthDeg, DEFAULT_CLUSTER_FANS.minHalfWidthDeg);
    assert.equal(fans[0].opacity, 1);
    assert.equal(fans[1].opacity, DEFAULT_CLUSTER_FANS.ghostFactor);
    assert.ok(fans.every((f) => !f.stale && f.ageS === 0));
    const later = clusterFans(snap, 1000 + 90);
    assert.ok(later[0].opacity < 1 && later[0].opacity > DEFAULT_CLUSTER_FANS.fadeFloor);
    assert.equal(later[0].stale, true);
    const old = clusterFans(snap, 1000 + 3600);
    assert.equal(old[0].opacity, DEFAULT_CLUSTER_FANS.fadeFloor);
    assert.equal(clusterFans(null, 1000).length, 0);
  });

  it("parses the estimator's snapshot clusters and belief extras defensively", () => {
    const snap = parseBeliefs({ t: 3021, beliefs: [{ id: "g1", status: "vocal", resolved: false, status_since_t: 2980,
      last_match_t: 3019.2, candidates: [{ lon: -61.54, lat: 15.64, weight: 1, sd_m: 140 }] }],
    clusters: [{ t: 3016.1, bearings_deg: [274.3, -228.3], axis_deg: 71.3, std_deg: 5.4, amplitude_db: null, n: 6,
      belief: "g1", array: { lon: -61.5289, lat: 15.6214, heading_deg: 203 } },
    { t: 3016.1, bearings_deg: [1], array: { lon: 0, lat: 0, heading_deg: 0 } }, "junk"] });
    assert.ok(snap !== null);
    assert.equal(snap.clusters.length, 1);
    assert.deepEqual(snap.clusters[0].bearings, [274.3, 131.7]);
    assert.equal(snap.clusters[0].belief, "g1");
    assert.equal(snap.beliefs[0].resolved, false);
    assert.equal(snap.beliefs[0].status_since_t, 2980);
    assert.deepEqual(parseBeliefs({ t: 1, beliefs: [] })?.clusters, []);
  });
});

describe("cluster hold", () => {
  it("keeps the last clusters through batches without any, up to the hold time, then drops them", () => {
    const prev = { t: 1000, beliefs: [], clusters: [cluster(270, 130, "g1", 995)] };
    const empty = (t: number) => ({ t, beliefs: [], clusters: [] });
    assert.equal(holdClusters(empty(1100), prev).clusters.length, 1);
    assert.equal(holdClusters(empty(995 + CLUSTER_HOLD_S + 1), prev).clusters.length, 0);
    const fresh = { t: 1010, beliefs: [], clusters: [cluster(10, 20, null, 1008)] };
    assert.equal(holdClusters(fresh, prev).clusters[0].t, 1008);
    // through the reducer: held fans are drawn stale
    const payload = (t: number, clusters: unknown[]) => ({ t, beliefs: [], clusters });
    let s = reduce(initialState(), { type: "event", seq: 1, server_time: 1000, event: { seq: 1, type: "belief_snapshot",
      t: 1000, payload: payload(1000, [{ t: 995, bearings_deg: [270, 130], std_deg: 3, n: 4, belief: null,
        array: ARRAY }]) } }, 0);
    s = reduce(s, { type: "event", seq: 2, server_time: 1100, event: { seq: 2, type: "belief_snapshot", t: 1100,
      payload: payload(1100, []) } }, 100);
    assert.equal(s.beliefs?.clusters.length, 1);
    assert.ok(clusterFans(s.beliefs, 1100).every((f) => f.stale && f.ageS === 105));
  });
});
