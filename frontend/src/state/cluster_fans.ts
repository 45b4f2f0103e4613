/**
 * AOA cluster fans (the estimator's `clusters` of the latest batch): what to draw, without Leaflet.
 *
 * A cluster is a group's mean angle to the towed array's axis, so it has two world bearings (the mirror pair).
 * Each becomes a wedge of +- std from the array's position. When the belief it matched is resolved, the bearing
 * nearer that belief's heaviest candidate is the real side ("real", drawn solid) and the other the mirror ghost
 * ("ghost", dashed and faint); otherwise both are drawn alike ("pair"). Fans fade with age and are flagged stale
 * past `staleAfterS` (server clock seconds). Bearings compass degrees, lengths metres.
 */
import { distanceM } from "../geo/geodesy";
import { ageFade } from "./selectors";
import type { Belief, BeliefSnapshot, Candidate, Cluster } from "./types";

export interface ClusterFanParams {
  /** fan length when no candidate gives one (unmatched cluster), metres */
  defaultLengthM: number;
  /** a matched fan reaches `overshoot` x the distance to its belief's farthest candidate, within these bounds */
  minLengthM: number;
  maxLengthM: number;
  overshoot: number;
  /** clamp of the wedge half-width (the cluster's std), degrees */
  minHalfWidthDeg: number;
  maxHalfWidthDeg: number;
  /** age (s) over which a fan fades to `fadeFloor` */
  fadeWindowS: number;
  fadeFloor: number;
  /** older than this (s): stale */
  staleAfterS: number;
  /** opacity factor of a mirror ghost */
  ghostFactor: number;
}

export const DEFAULT_CLUSTER_FANS: ClusterFanParams = {
  defaultLengthM: 4000, minLengthM: 2500, maxLengthM: 8000, overshoot: 1.25, minHalfWidthDeg: 0.5,
  maxHalfWidthDeg: 20, fadeWindowS: 180, fadeFloor: 0.2, staleAfterS: 60, ghostFactor: 0.4,
};

export type FanRole = "pair" | "real" | "ghost";

export interface ClusterFan {
  /** stable while the same cluster is shown: `${t}|${cluster index}|${side}` */
  key: string;
  cluster: number;
  /** 0 or 1: which of the cluster's bearings */
  side: 0 | 1;
  belief: string | null;
  /** the matched belief's status (its colour), null when unmatched */
  status: string | null;
  bearing: number;
  halfWidthDeg: number;
  lengthM: number;
  origin: [number, number];
  role: FanRole;
  ageS: number;
  opacity: number;
  stale: boolean;
}

const D2R = Math.PI / 180;

/** Initial great-circle bearing from point 1 to point 2, compass degrees [0, 360). */
export function initialBearing(lat1: number, lon1: number, lat2: number, lon2: number): number {
  const p1 = lat1 * D2R, p2 = lat2 * D2R, dl = (lon2 - lon1) * D2R;
  const y = Math.sin(dl) * Math.cos(p2);
  const x = Math.cos(p1) * Math.sin(p2) - Math.sin(p1) * Math.cos(p2) * Math.cos(dl);
  return ((Math.atan2(y, x) / D2R) % 360 + 360) % 360;
}

/** Smallest absolute difference of two compass angles, [0, 180]. */
export function angleDiff(a: number, b: number): number {
  const d = Math.abs(((a - b) % 360 + 360) % 360);
  return d > 180 ? 360 - d : d;
}

function heaviest(b: Belief): Candidate | null {
  let best: Candidate | null = null;
  for (const c of b.candidates) if (best === null || c.weight > best.weight) best = c;
  return best;
}

/** Is the belief's mirror ambiguity resolved? The server's flag, else "only one candidate". */
export function isResolved(b: Belief): boolean {
  return b.resolved ?? b.candidates.length === 1;
}

/** Index of the cluster bearing on the resolved belief's side, or null while the belief is unresolved. */
export function realSide(c: Cluster, b: Belief | undefined): 0 | 1 | null {
  if (b === undefined || !isResolved(b)) return null;
  const k = heaviest(b);
  if (k === null) return null;
  const toward = initialBearing(c.array.lat, c.array.lon, k.lat, k.lon);
  return angleDiff(c.bearings[0], toward) <= angleDiff(c.bearings[1], toward) ? 0 : 1;
}

function fanLength(c: Cluster, b: Belief | undefined, p: ClusterFanParams): number {
  if (b === undefined || b.candidates.length === 0) return p.defaultLengthM;
  const far = Math.max(...b.candidates.map((k) => distanceM(c.array.lat, c.array.lon, k.lat, k.lon)));
  return Math.min(p.maxLengthM, Math.max(p.minLengthM, far * p.overshoot));
}

/** The wedges to draw for the snapshot's clusters at server time `now` (null: before any server message). */
export function clusterFans(snap: BeliefSnapshot | null, now: number | null,
  p: ClusterFanParams = DEFAULT_CLUSTER_FANS): ClusterFan[] {
  if (snap === null) return [];
  const byId = new Map(snap.beliefs.map((b) => [b.id, b]));
  const out: ClusterFan[] = [];
  for (const [i, c] of snap.clusters.entries()) {
    const b = c.belief === null ? undefined : byId.get(c.belief);
    const ageS = now === null ? 0 : Math.max(0, now - c.t);
    const fade = ageFade(ageS, p.fadeWindowS, p.fadeFloor);
    const real = realSide(c, b);
    const half = Math.min(p.maxHalfWidthDeg, Math.max(p.minHalfWidthDeg, c.std_deg ?? p.minHalfWidthDeg));
    const lengthM = fanLength(c, b, p);
    for (const side of [0, 1] as const) {
      const role: FanRole = real === null ? "pair" : real === side ? "real" : "ghost";
      out.push({ key: `${c.t}|${i}|${side}`, cluster: i, side, belief: b === undefined ? null : b.id,
        status: b === undefined ? null : b.status, bearing: c.bearings[side], halfWidthDeg: half, lengthM,
        origin: [c.array.lat, c.array.lon], role, ageS, opacity: role === "ghost" ? fade * p.ghostFactor : fade,
        stale: ageS > p.staleAfterS });
    }
  }
  return out;
}

/** How long (s of data time) the last clusters stay drawn, stale, after batches without any (a silent group). */
export const CLUSTER_HOLD_S = 600;

/**
 * A new snapshot whose latest batch had no clusters keeps the previous snapshot's (they age and turn stale on the
 * map instead of vanishing), for up to `holdS` after their own time.
 */
export function holdClusters(next: BeliefSnapshot, prev: BeliefSnapshot | null, holdS = CLUSTER_HOLD_S): BeliefSnapshot {
  if (next.clusters.length > 0 || prev === null || prev.clusters.length === 0) return next;
  const newest = Math.max(...prev.clusters.map((c) => c.t));
  return next.t - newest <= holdS && newest <= next.t ? { ...next, clusters: prev.clusters } : next;
}
