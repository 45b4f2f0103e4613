/**
 * Defensive readers for server JSON: the console must never crash on a field it did not expect.
 * Each returns null (or an empty list) for anything malformed.
 */
import type {
  AcousticBatch, BearingPair, Belief, BeliefSnapshot, BoatState, Candidate, Cluster, Encounter, Health, Particle,
  TrackPoint,
} from "./types";

type Obj = Record<string, unknown>;

export function isObj(v: unknown): v is Obj {
  return typeof v === "object" && v !== null && !Array.isArray(v);
}

export function num(v: unknown): number | null {
  return typeof v === "number" && Number.isFinite(v) ? v : null;
}

function str(v: unknown): string | null {
  return typeof v === "string" ? v : null;
}

/** Normalise compass degrees into [0, 360). */
export function wrap360(deg: number): number {
  const r = deg % 360;
  return r < 0 ? r + 360 : r;
}

/** The mirror pair of a linear-array angle: heading + angle and heading - angle, compass degrees. */
export function mirrorPair(headingDeg: number, angleDeg: number): [number, number] {
  return [wrap360(headingDeg + angleDeg), wrap360(headingDeg - angleDeg)];
}

export function parseBoat(v: unknown): BoatState | null {
  if (!isObj(v)) return null;
  const t = num(v.t), lat = num(v.lat), lon = num(v.lon);
  if (t === null || lat === null || lon === null) return null;
  return { t, lat, lon, heading_deg: num(v.heading_deg), cog_deg: num(v.cog_deg), sog_mps: num(v.sog_mps) };
}

export function parseTrack(v: unknown): TrackPoint[] {
  if (!Array.isArray(v)) return [];
  const out: TrackPoint[] = [];
  for (const p of v) {
    if (!Array.isArray(p) || p.length < 3) continue;
    const t = num(p[0]), lon = num(p[1]), lat = num(p[2]);
    if (t !== null && lon !== null && lat !== null) out.push([t, lon, lat]);
  }
  return out;
}

function parseArray(v: unknown): AcousticBatch["array"] | null {
  if (!isObj(v)) return null;
  const lat = num(v.lat), lon = num(v.lon), h = num(v.heading_deg);
  return lat === null || lon === null || h === null ? null : { lat, lon, heading_deg: h };
}

/** A snapshot's acoustic entry: bearings already as mirror pairs. */
export function parseSnapshotBatch(v: unknown): AcousticBatch | null {
  if (!isObj(v)) return null;
  const seq = num(v.seq), t = num(v.t), array = parseArray(v.array);
  if (seq === null || t === null || array === null || !Array.isArray(v.bearings)) return null;
  const bearings: BearingPair[] = [];
  for (const b of v.bearings) {
    if (!Array.isArray(b)) continue;
    const b1 = num(b[0]), b2 = num(b[1]);
    if (b1 !== null && b2 !== null) bearings.push([wrap360(b1), wrap360(b2), num(b[2]), num(b[3])]);
  }
  return { seq, t, array, bearings };
}

/** An `acoustic_aoa_batch` event payload (contracts.md): compute the mirror pairs here. */
export function parseBatchEvent(seq: number, t: number, payload: Obj): AcousticBatch | null {
  const array = parseArray(payload.array);
  if (array === null || !Array.isArray(payload.detections)) return null;
  const bearings: BearingPair[] = [];
  for (const d of payload.detections) {
    if (!isObj(d)) continue;
    const a = num(d.angle_deg);
    if (a === null) continue;
    const [b1, b2] = mirrorPair(array.heading_deg, a);
    bearings.push([b1, b2, num(d.std_deg), num(d.amplitude_db)]);
  }
  return { seq, t: num(payload.t) ?? t, array, bearings };
}

function parseCandidate(v: unknown): Candidate | null {
  if (!isObj(v)) return null;
  const lon = num(v.lon), lat = num(v.lat);
  if (lon === null || lat === null) return null;
  return { lon, lat, weight: num(v.weight) ?? 0, sd_m: num(v.sd_m) ?? 0 };
}

/** Particles as [[lon, lat, w], ...] or [{lon, lat, weight}, ...]; anything else is no particles. */
function parseParticles(v: unknown): Particle[] {
  if (!Array.isArray(v)) return [];
  const out: Particle[] = [];
  for (const p of v) {
    if (Array.isArray(p)) {
      const lon = num(p[0]), lat = num(p[1]);
      if (lon !== null && lat !== null) out.push([lon, lat, num(p[2]) ?? 1]);
    } else if (isObj(p)) {
      const lon = num(p.lon), lat = num(p.lat);
      if (lon !== null && lat !== null) out.push([lon, lat, num(p.weight ?? p.w) ?? 1]);
    }
  }
  return out;
}

/** A snapshot cluster (docs/estimator.md): needs t, a pair of finite bearings and the array pose. */
export function parseCluster(v: unknown): Cluster | null {
  if (!isObj(v) || !Array.isArray(v.bearings_deg)) return null;
  const t = num(v.t), b1 = num(v.bearings_deg[0]), b2 = num(v.bearings_deg[1]), array = parseArray(v.array);
  if (t === null || b1 === null || b2 === null || array === null) return null;
  return { t, bearings: [wrap360(b1), wrap360(b2)], axis_deg: num(v.axis_deg), std_deg: num(v.std_deg),
    amplitude_db: num(v.amplitude_db), n: num(v.n) ?? 0, belief: str(v.belief), array };
}

export function parseBeliefs(v: unknown): BeliefSnapshot | null {
  if (!isObj(v) || !Array.isArray(v.beliefs)) return null;
  const t = num(v.t);
  if (t === null) return null;
  const beliefs: Belief[] = [];
  for (const b of v.beliefs) {
    if (!isObj(b)) continue;
    const candidates = Array.isArray(b.candidates)
      ? b.candidates.map(parseCandidate).filter((c): c is Candidate => c !== null) : [];
    beliefs.push({ id: str(b.id) ?? `#${beliefs.length + 1}`, status: str(b.status) ?? "unknown", candidates,
      particles: parseParticles(b.particles), resolved: typeof b.resolved === "boolean" ? b.resolved : null,
      status_since_t: num(b.status_since_t), last_match_t: num(b.last_match_t) });
  }
  const clusters = Array.isArray(v.clusters)
    ? v.clusters.map(parseCluster).filter((c): c is Cluster => c !== null) : [];
  return { t, beliefs, clusters };
}

export function parseEncounter(v: unknown): Encounter | null {
  if (!isObj(v)) return null;
  const name = str(v.name);
  return name === null ? null : { name, started_t: num(v.started_t) };
}

function countMap(v: unknown): Record<string, number> {
  const out: Record<string, number> = {};
  if (isObj(v)) for (const [k, n] of Object.entries(v)) { const x = num(n); if (x !== null) out[k] = x; }
  return out;
}

export function parseHealth(v: unknown): Health | null {
  if (!isObj(v)) return null;
  const rej = isObj(v.rejected) ? v.rejected : {};
  return {
    status: str(v.status) ?? "unknown",
    last_seq: num(v.last_seq),
    rejected: { total: num(rej.total) ?? 0, by_source: countMap(rej.by_source), by_reason: countMap(rej.by_reason) },
    uptime_s: num(v.uptime_s),
    encounter: str(v.encounter),
  };
}
