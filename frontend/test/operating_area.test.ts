import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { destination } from "../src/geo/geodesy";
import { areaKey, insideArea, insidePolygon, parseArea } from "../src/state/operating_area";
import { initialState, reduce } from "../src/state/reducer";

describe("operating area", () => {
  it("reads the circle and the polygon of the [safety] settings, null when neither is set", () => {
    assert.equal(parseArea({ area_centre_lat: null, area_centre_lon: null, area_radius_m: null, area_polygon: [] }), null);
    assert.equal(parseArea(undefined), null);
    assert.equal(parseArea({ area_polygon: [[15, -61], [15.1, -61]] }), null, "two vertices are no polygon");
    const a = parseArea({ area_centre_lat: 15.29, area_centre_lon: -61.43, area_radius_m: 8000,
      area_polygon: [[15.2, -61.5], [15.4, -61.5], [15.4, -61.3], "x", [15.2, -61.3]] });
    assert.deepEqual(a?.circle, { lat: 15.29, lon: -61.43, radius_m: 8000 });
    assert.equal(a?.polygon.length, 4);
    assert.notEqual(areaKey(a), areaKey(null));
  });

  it("inside tests agree with the check point's rule (inside both)", () => {
    const sq: [number, number][] = [[15.2, -61.5], [15.4, -61.5], [15.4, -61.3], [15.2, -61.3]];
    assert.equal(insidePolygon(15.3, -61.4, sq), true);
    assert.equal(insidePolygon(15.45, -61.4, sq), false);
    const area = { circle: { lat: 15.3, lon: -61.4, radius_m: 5000 }, polygon: sq };
    const [inLat, inLon] = destination(15.3, -61.4, 45, 4900);
    const [outLat, outLon] = destination(15.3, -61.4, 45, 5100);
    assert.equal(insideArea(area, inLat, inLon), true);
    assert.equal(insideArea(area, outLat, outLon), false);
    assert.equal(insideArea({ circle: null, polygon: sq }, outLat, outLon), true);
  });

  it("comes from the snapshot's safety section", () => {
    const s = reduce(initialState(), { type: "snapshot", seq: 3, server_time: 10, state: {
      safety: { reserve_s: 120, area_centre_lat: 15.29, area_centre_lon: -61.43, area_radius_m: 8000, area_polygon: [] } } }, 0);
    assert.deepEqual(s.area, { circle: { lat: 15.29, lon: -61.43, radius_m: 8000 }, polygon: [] });
    assert.equal(reduce(initialState(), { type: "snapshot", seq: 3, server_time: 10, state: {} }, 0).area, null);
  });
});
