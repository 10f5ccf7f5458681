// Reconnect delays for the live WebSocket: exponential with a cap and jitter, so a
// restarted backend is not hit by every dashboard in the same millisecond.

export interface BackoffOptions {
  initialMs: number;
  maxMs: number;
  factor: number;
  /** Fraction of the delay drawn at random (0 = none, 0.2 = ±20 %). */
  jitter: number;
}

export const DEFAULT_BACKOFF: BackoffOptions = {
  initialMs: 500,
  maxMs: 5_000,
  factor: 2,
  jitter: 0.2,
};

/** Delay before reconnect attempt `attempt` (1-based), in milliseconds. */
export function backoffDelayMs(
  attempt: number,
  options: BackoffOptions = DEFAULT_BACKOFF,
  random: () => number = Math.random,
): number {
  if (!Number.isInteger(attempt) || attempt < 1) {
    throw new RangeError(`attempt must be an integer >= 1, got ${attempt}`);
  }
  const base = Math.min(options.maxMs, options.initialMs * options.factor ** (attempt - 1));
  const spread = base * options.jitter * (2 * random() - 1);
  return Math.round(Math.min(options.maxMs, Math.max(0, base + spread)));
}
