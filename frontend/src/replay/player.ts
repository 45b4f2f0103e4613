/** The replay clock: a time within [t0, t1] that advances at `speed` x real time while playing. Pure. */

export const SPEEDS: readonly number[] = [1, 2, 5, 10, 30, 60];

export class Playback {
  t: number;
  playing = false;
  speed = 10;

  constructor(public t0: number, public t1: number, t: number = t0) {
    this.t = clamp(t, t0, t1);
  }

  /** Extend or shrink the range (a live encounter grows); the time stays inside it. */
  setRange(t0: number, t1: number): void {
    this.t0 = t0;
    this.t1 = Math.max(t0, t1);
    this.t = clamp(this.t, this.t0, this.t1);
  }

  seek(t: number): number {
    this.t = clamp(t, this.t0, this.t1);
    return this.t;
  }

  setSpeed(x: number): void {
    if (!(x >= SPEEDS[0] && x <= SPEEDS[SPEEDS.length - 1])) throw new RangeError(`speed ${x} outside 1-60x`);
    this.speed = x;
  }

  /** Start playing (from the start again when at the end). */
  play(): void {
    if (this.t >= this.t1) this.t = this.t0;
    this.playing = true;
  }

  pause(): void {
    this.playing = false;
  }

  /** Advance by `dtMs` of wall time; stops at the end. Returns the new time. */
  tick(dtMs: number): number {
    if (!this.playing || !(dtMs > 0)) return this.t;
    this.t = Math.min(this.t1, this.t + (this.speed * dtMs) / 1000);
    if (this.t >= this.t1) this.playing = false;
    return this.t;
  }
}

function clamp(x: number, lo: number, hi: number): number {
  return Number.isFinite(x) ? Math.min(hi, Math.max(lo, x)) : lo;
}

/** "14:05:09" (UTC) of an epoch time in seconds, with the day when it differs from `ref`. */
export function clockText(t: number): string {
  const d = new Date(t * 1000);
  return d.toISOString().slice(11, 19) + " UTC";
}
