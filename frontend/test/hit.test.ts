import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { nearestHit } from "../src/map/hit";

describe("nearestHit", () => {
  // Two mirror candidates 30 px apart whose tap reaches (marker radius + 16 px tolerance) overlap: the walkthrough
  // tapped the centre of the first six times and got the second, drawn later, every time.
  const pair = [{ x: 100, y: 100, reach: 35 }, { x: 130, y: 100, reach: 33 }];

  it("gives a tap to the nearest centre, not to the shape drawn last", () => {
    assert.equal(nearestHit(pair, 100, 100), 0);
    assert.equal(nearestHit(pair, 112, 104), 0);
    assert.equal(nearestHit(pair, 118, 100), 1);
    assert.equal(nearestHit(pair, 130, 100), 1);
  });

  it("only within an item's own reach", () => {
    assert.equal(nearestHit(pair, 100, 136), null);
    assert.equal(nearestHit(pair, 66, 100), 0);
    assert.equal(nearestHit(pair, 64, 100), null);
    assert.equal(nearestHit([{ x: 0, y: 0, reach: 5 }, { x: 20, y: 0, reach: 30 }], 4, 0), 0);
    assert.equal(nearestHit([{ x: 0, y: 0, reach: 3 }, { x: 20, y: 0, reach: 30 }], 4, 0), 1);
    assert.equal(nearestHit([], 0, 0), null);
  });
});
