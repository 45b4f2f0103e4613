import assert from "node:assert/strict";
import { describe, it } from "node:test";
import type { Position } from "geojson";
import { destination, distanceM, nearLon, wrapLon } from "../src/geo/geodesy";
import {
  ANCHOR_DEG, anchorRef, continuousRing, lonSpan, placeFeatures, placePolygon, tornPolygons,
} from "../src/map/lon_frame";
import { insideArea, insidePolygon } from "../src/state/operating_area";
import { initialState, reduce } from "../src/state/reducer";
import type { EventMessage, ServerMessage } from "../src/state/types";

const close = (a: number, b: number, tol = 1e-9) => assert.ok(Math.abs(a - b) <= tol, `${a} != ${b}`);

/** A random generator with a seed (mulberry32), so the property loops are the same every run. */
function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

describe("longitudes on the map's plane", () => {
  it("wrapLon is [-180, 180) and exact inside it", () => {
    close(wrapLon(180), -180);
    close(wrapLon(-180), -180);
    close(wrapLon(190), -170);
    close(wrapLon(359.5), -0.5);
    close(wrapLon(-540.25), 179.75);
    for (const x of [-179.999, -61.4321, 0, 12.5, 179.99]) assert.equal(wrapLon(x), x);
  });

  it("nearLon picks the copy within 180 deg of the reference", () => {
    close(nearLon(-179.99, 179.9), 180.01);
    close(nearLon(179.99, -179.9), -180.01);
    close(nearLon(179, -180.015), -181);
    assert.equal(nearLon(-61.4, -61), -61.4);
    const r = rng(1);
    for (let i = 0; i < 500; i++) {
      const lon = 360 * r() - 180, ref = 1000 * r() - 500;
      const n = nearLon(lon, ref);
      assert.ok(n >= ref - 180 && n < ref + 180 + 1e-9, `${n} vs ${ref}`);
      close(wrapLon(n), lon, 1e-9);
    }
  });

  it("the reference follows the view only when it moves more than ANCHOR_DEG", () => {
    assert.equal(anchorRef(-61.4, -61.0), -61.4);
    assert.equal(anchorRef(-61.4, -61.4 + ANCHOR_DEG), -61.4);
    assert.equal(anchorRef(-61.4, -180.015), -180.015, "the console jumped to a boat off Fiji");
    assert.equal(anchorRef(179.9, 180.3), 179.9);
  });

  it("a track across 180 deg is drawn short, and keeps its geometry", () => {
    // 2 km east from 600 m west of the antimeridian, off Taveuni
    const pts: [number, number][] = [];
    for (let d = 0; d <= 2000; d += 100) pts.push(destination(-16.8, 179.9944, 90, d));
    assert.ok(pts.some((p) => p[1] < 0) && pts.some((p) => p[1] > 0), "the raw track crosses 180 deg");
    assert.ok(lonSpan(pts.map((p) => p[1])) > 359, "raw, it would span the world");
    const ref = pts[0][1];
    const drawn = pts.map(([la, lo]) => [la, nearLon(lo, ref)] as [number, number]);
    assert.ok(lonSpan(drawn.map((p) => p[1])) < 0.02, `drawn span ${lonSpan(drawn.map((p) => p[1]))}`);
    for (let i = 1; i < drawn.length; i++) {
      close(distanceM(...drawn[i - 1], ...drawn[i]), 100, 0.5);
    }
    assert.equal(lonSpan([]), 0);
  });

});

describe("base-map polygons", () => {
  // Natural Earth's piece of Fiji that crosses 180 deg (dist/basemap/land50m.geojson), as world-atlas writes it
  const fiji: Position[] = [[-180, -16.49], [180, -16.54], [179.986, -16.523], [179.99, -16.5], [-180, -16.49]];

  it("a ring across 180 deg is made continuous", () => {
    const c = continuousRing(fiji);
    assert.ok(c !== null);
    const lons = c.map((p) => p[0]);
    assert.ok(Math.max(...lons) - Math.min(...lons) < 0.02, lons.join(","));
    assert.deepEqual(c.map((p) => p[1]), fiji.map((p) => p[1]));
  });

  it("a ring around the pole is left as it is", () => {
    const antarctic: Position[] = [[-180, -84], [-90, -80], [0, -70], [90, -75], [179.6, -84.2], [-180, -84]];
    assert.equal(continuousRing(antarctic), null);
    assert.deepEqual(placePolygon([antarctic], 100), [antarctic]);
  });

  it("each polygon moves whole to the copy nearest the reference", () => {
    const square = (lon: number): Position[] => [[lon, 0], [lon + 2, 0], [lon + 2, 2], [lon, 2], [lon, 0]];
    // a boat off Fiji after the console jumped there from Dominica: reference -180.015
    const placed = placePolygon([square(177)], -180.015)[0];
    assert.deepEqual(placed.map((p) => p[0]), [-183, -181, -181, -183, -183]);
    const fijiPlaced = placePolygon([fiji], -180.015)[0].map((p) => p[0]);
    assert.ok(fijiPlaced.every((x) => x > -180.03 && x < -179.99), fijiPlaced.join(","));
    // Australia (113-153 E) straddles Dominica's antipode (118.6 E) and is not torn: one shift for the whole polygon
    const aus: Position[] = [[113, -22], [153, -28], [146, -39], [115, -34], [113, -22]];
    const ausPlaced = placePolygon([aus], -61.4)[0].map((p) => p[0]);
    assert.equal(Math.max(...ausPlaced) - Math.min(...ausPlaced), 40);
    // a hole is kept inside its polygon across 180 deg: an island with a lake, both crossing the line
    const island: Position[] = [[179.9, -17], [-179.9, -17], [-179.9, -17.2], [179.9, -17.2], [179.9, -17]];
    const lake: Position[] = [[-179.95, -17.05], [179.95, -17.05], [179.95, -17.15], [-179.95, -17.15], [-179.95, -17.05]];
    const [outerPlaced, lakePlaced] = placePolygon([island, lake], -61.4);
    const lakeLons = lakePlaced.map((p) => p[0]), outerLons = outerPlaced.map((p) => p[0]);
    assert.ok(Math.min(...lakeLons) > Math.min(...outerLons) && Math.max(...lakeLons) < Math.max(...outerLons),
      `${lakeLons} inside ${outerLons}`);
    // a polygon in the reference's half of the world is returned with its numbers exact
    assert.deepEqual(placePolygon([square(-62)], -61.4), [square(-62)]);
  });

  it("counts polygons torn across the world: none once placed, but the polar ring", () => {
    const eurasiaLike: Position[] = [[-10, 60], [100, 70], [179.8, 65], [-180, 65.1], [-170, 66], [-180, 69], [179.9, 69],
      [60, 75], [-10, 60]];
    const antarctic: Position[] = [[-180, -84], [-90, -80], [0, -70], [90, -75], [179.6, -84.2], [-180, -84]];
    const fc = (rings: Position[][]) => ({ type: "FeatureCollection" as const, features: [{ type: "Feature" as const,
      properties: {}, geometry: { type: "MultiPolygon" as const, coordinates: rings.map((r) => [r]) } }] });
    assert.equal(tornPolygons(fc([eurasiaLike, antarctic])), 2, "as written in the file");
    assert.equal(tornPolygons(placeFeatures(fc([eurasiaLike, antarctic]), -61.4)), 1);
    assert.equal(tornPolygons(placeFeatures(fc([eurasiaLike, fiji]), 179.9)), 0);
    assert.equal(tornPolygons(null), 0);
  });

  it("placed polygons are continuous and near the reference for any reference (property)", () => {
    const r = rng(7);
    for (let i = 0; i < 200; i++) {
      const ref = 720 * r() - 360;
      const w = 360 * r() - 180;
      const ring: Position[] = [];
      for (let k = 0; k <= 8; k++) ring.push([wrapLon(w + (k < 8 ? 3 * Math.sin(k) + k * 0.5 : 0)), 10 + Math.cos(k)]);
      ring[8] = ring[0];
      const fc = placeFeatures({ type: "FeatureCollection", features: [{ type: "Feature", properties: { level: 1 },
        geometry: { type: "Polygon", coordinates: [ring] } }] }, ref);
      const g = fc.features[0].geometry;
      assert.equal(g.type, "Polygon");
      if (g.type !== "Polygon") continue;
      const lons = g.coordinates[0].map((p) => p[0]);
      for (let k = 1; k < lons.length; k++) assert.ok(Math.abs(lons[k] - lons[k - 1]) < 10, lons.join(","));
      const mid = (Math.max(...lons) + Math.min(...lons)) / 2;
      assert.ok(Math.abs(mid - ref) <= 180 + 1e-9, `${mid} vs ${ref}`);
      lons.forEach((x, k) => close(wrapLon(x), wrapLon(ring[k][0] as number), 1e-9));
      assert.deepEqual(fc.features[0].properties, { level: 1 });
    }
  });
});

describe("positions across 180 deg in the console state", () => {
  it("an operating area across 180 deg contains the boat on either side", () => {
    const sq: [number, number][] = [[-16.9, 179.95], [-16.7, 179.95], [-16.7, -179.95], [-16.9, -179.95]];
    assert.equal(insidePolygon(-16.8, 179.99, sq), true);
    assert.equal(insidePolygon(-16.8, -179.99, sq), true);
    assert.equal(insidePolygon(-16.8, 179.9, sq), false);
    assert.equal(insidePolygon(-16.8, -179.9, sq), false);
    assert.equal(insideArea({ circle: { lat: -16.8, lon: 179.999, radius_m: 1000 }, polygon: sq }, -16.8, -179.999), true);
  });

  it("the UAV track throttle measures a step across 180 deg in metres", () => {
    const T0 = 1_797_222_384;
    const air = { type: "uav_telemetry", source: "mavlink", lat: -16.8, alt_m: 30, heading_deg: 90, battery_pct: 80,
      remaining_flight_s: 600, mode: "GUIDED", armed: true, landed: "in_air", link: "ok" };
    const tel = (seq: number, t: number, lon: number): EventMessage =>
      ({ type: "event", seq, server_time: t, event: { seq, type: "uav_telemetry", t, payload: { ...air, t, lon } } });
    const msgs: ServerMessage[] = [
      { type: "snapshot", seq: 1, server_time: T0, state: { encounter: { name: "fiji", started_t: T0 } } },
      tel(2, T0 + 1, 179.999995), tel(3, T0 + 2, -179.999995), tel(4, T0 + 3, -179.99996)];
    const s = msgs.reduce((st, m, i) => reduce(st, m, 1000 + 100 * i), initialState());
    // 1.1 m across the line is under the 2 m step; the next point, 4.8 m on, is kept
    assert.deepEqual(s.uavTrack.map((p) => p[0]), [T0 + 1, T0 + 3]);
  });
});
