// The live socket's reconnect delays (run by `npm test` in frontend/).
import assert from "node:assert/strict";
import { test } from "node:test";
import { backoffDelayMs, DEFAULT_BACKOFF } from "../../../frontend/src/backoff.ts";

const noJitter = { ...DEFAULT_BACKOFF, jitter: 0 };

test("reconnect delay doubles from the initial delay", () => {
  assert.deepEqual(
    [1, 2, 3, 4].map((n) => backoffDelayMs(n, noJitter)),
    [500, 1000, 2000, 4000],
  );
});

test("reconnect delay never exceeds the cap, even with jitter", () => {
  assert.equal(backoffDelayMs(30, noJitter), 5_000);
  assert.equal(backoffDelayMs(30, DEFAULT_BACKOFF, () => 1), 5_000);
});

test("jitter spreads the delay by the stated fraction around the base", () => {
  assert.equal(backoffDelayMs(2, DEFAULT_BACKOFF, () => 0), 800);
  assert.equal(backoffDelayMs(2, DEFAULT_BACKOFF, () => 1), 1200);
});

test("an attempt number below one is refused", () => {
  assert.throws(() => backoffDelayMs(0), /attempt must be an integer >= 1/);
});
