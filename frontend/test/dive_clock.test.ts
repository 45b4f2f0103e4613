import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { diveClockView, diveClockViews, formatClock, newlyOpened, parseDiveClocks } from "../src/state/dive_clock";
import { initialState, reduce } from "../src/state/reducer";
import type { DiveClock } from "../src/state/types";

// What app/dive_clock.py publishes for a group clicking since t=1000, computed at t=1600 (default dive model)
const DIVING = { id: "g1", status: "vocal", phase: "dive", basis: "clicks_began", since_t: 1000, elapsed_s: 600,
  t: 1600, at_surface: false, opens_t: 2130, overdue_t: 4910, start_t: [2130, 3030, 4910], end_t: [2520, 3570, 5470],
  start_mean_t: 3173.5, end_mean_t: 3709.9 };
const SILENT = { id: "g2", status: "silent", phase: "surface", basis: "clicks_stopped", since_t: 1500, elapsed_s: 100,
  t: 1600, at_surface: true, opens_t: 1500, overdue_t: 2330, start_t: [1500, 1500, 1500], end_t: [1740, 2030, 2330] };
// the same dive at t=2150: the conditioned 5 % has moved ahead (2290) but the window opened at 2130 and stays open
const DIVING_LATER = { ...DIVING, t: 2150, elapsed_s: 1150, start_t: [2290, 3350, 5040], end_t: [2700, 3900, 5600] };

function clock(v: Record<string, unknown>): DiveClock {
  const c = parseDiveClocks([v]);
  assert.ok(c !== null && c.length === 1);
  return c[0];
}

describe("dive clocks", () => {
  it("parses the server's clocks and drops malformed ones", () => {
    assert.equal(parseDiveClocks("x"), null);
    assert.deepEqual(parseDiveClocks([{ id: "g1" }, 3, { ...DIVING, start_t: [1, 2] }]), []);
    const c = clock(DIVING);
    assert.equal(c.phase, "dive");
    assert.deepEqual(c.start_t, [2130, 3030, 4910]);
  });

  it("diving: closed, then open at the 5 % time, overdue past the 95 % time", () => {
    const c = clock(DIVING);
    const v = diveClockView(c, 1600);
    assert.equal(v.state, "closed");
    assert.equal(v.sinceS, 600);
    assert.equal(v.opensInS, 530);
    assert.deepEqual(v.rangeS, [530, 1430, 3310]);
    assert.equal(v.alert, false);
    assert.match(v.text, /window opens in 9 min; surfaces likely in 9 min–55 min \(median 24 min\)/);
    const open = diveClockView(c, 2200);
    assert.equal(open.state, "open");
    assert.equal(open.alert, true);
    assert.equal(open.opensInS, 0);
    assert.match(open.text, /OPEN: likely within 45 min/);
    assert.equal(diveClockView(c, 5000).state, "overdue");
    const later = diveClockView(clock(DIVING_LATER), 2150);
    assert.equal(later.state, "open", "open from the dive's own 5 % time, not the moving conditioned one");
    assert.deepEqual(later.rangeS, [140, 1200, 2890]);
    assert.equal(diveClockView(clock({ ...DIVING, overdue_t: undefined }), 4900).state, "open", "old servers");
  });

  it("silent: at the surface since the clicks stopped, dives again per the surface duration", () => {
    const v = diveClockView(clock(SILENT), 1600);
    assert.equal(v.state, "surface");
    assert.equal(v.sinceS, 100);
    assert.equal(v.sinceLabel, "since clicks stopped");
    assert.deepEqual(v.rangeS, [140, 430, 730]);
    assert.equal(v.alert, false, "silent may be a pause: no alert");
    const surfaced = diveClockView(clock({ ...SILENT, status: "surfaced" }), 1600);
    assert.equal(surfaced.state, "surface");
    assert.equal(surfaced.alert, true);
    assert.equal(diveClockView(clock(SILENT), 1600 + 120).stale, true);
    assert.match(v.text, /^likely at the surface; dives again in ~7 min/, "an older server: no odds");
  });

  it("silent with the estimator's odds: says how likely a surfacing is, and still does not alert", () => {
    const c = clock({ ...SILENT, p_surface: 0.3 });
    assert.equal(c.p_surface, 0.3);
    const v = diveClockView(c, 1600);
    assert.equal(v.state, "surface");
    assert.equal(v.alert, false);
    assert.match(v.text, /^silent: 30 % likely at the surface, else a pause in its dive; if up, dives again in ~7 min/);
    assert.equal(clock({ ...SILENT, p_surface: "x" }).p_surface, null);
    assert.equal(clock({ ...SILENT, p_surface: 7 }).p_surface, 1);
  });

  it("orders open windows first and alerts only on a change seen by this tablet", () => {
    const views = diveClockViews([clock(DIVING), clock(SILENT)], 1600);
    assert.deepEqual(views.map((v) => v.id), ["g2", "g1"]);
    assert.deepEqual(diveClockViews([clock(DIVING)], null), []);
    const before = new Map(diveClockViews([clock(DIVING), clock(SILENT)], 2100).map((v) => [v.id, v.alert]));
    assert.deepEqual([...before], [["g2", false], ["g1", false]]);
    assert.deepEqual(newlyOpened(before, diveClockViews([clock(DIVING), clock(SILENT)], 2200)), ["g1"]);
    assert.deepEqual(newlyOpened(before, diveClockViews([clock({ ...SILENT, status: "surfaced" })], 1600)), ["g2"]);
    assert.deepEqual(newlyOpened(new Map(), diveClockViews([clock(DIVING)], 2200)), [], "first sight: no alert");
    assert.deepEqual(newlyOpened(new Map([["g1", true]]), diveClockViews([clock(DIVING)], 2300)), []);
  });

  it("formats clocks", () => {
    assert.equal(formatClock(65), "1:05");
    assert.equal(formatClock(3725), "1:02:05");
    assert.equal(formatClock(-3), "0:00");
  });

  it("the reducer takes clocks from the snapshot and from belief_snapshot event messages", () => {
    let s = reduce(initialState(), { type: "snapshot", seq: 1, server_time: 1600, state: { dive_clocks: [DIVING] } }, 0);
    assert.deepEqual(s.diveClocks.map((c) => c.id), ["g1"]);
    s = reduce(s, { type: "event", seq: 2, server_time: 1610, event: { seq: 2, type: "belief_snapshot", t: 1610,
      payload: { t: 1610, beliefs: [] } }, dive_clocks: [SILENT] }, 10);
    assert.deepEqual(s.diveClocks.map((c) => c.id), ["g2"]);
    s = reduce(s, { type: "event", seq: 3, server_time: 1620, event: { seq: 3, type: "boat_fix", t: 1620,
      payload: { t: 1620, lat: 15, lon: -61 } } }, 20);
    assert.deepEqual(s.diveClocks.map((c) => c.id), ["g2"], "other events keep them");
  });
});
