import assert from "node:assert/strict";
import { describe, it } from "node:test";
import { leftInner } from "../src/map/follow";

describe("leftInner", () => {
  it("keeps still while the boat is inside the inner box, pans once it leaves it", () => {
    assert.equal(leftInner(500, 350, 1000, 700), false);
    assert.equal(leftInner(201, 141, 1000, 700), false);
    assert.equal(leftInner(199, 350, 1000, 700), true);
    assert.equal(leftInner(500, 561, 1000, 700), true);
    assert.equal(leftInner(-50, 350, 1000, 700), true);
    assert.equal(leftInner(500, 350, 1000, 700, 0.49), false);
  });
});
