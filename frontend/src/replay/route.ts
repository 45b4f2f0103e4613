/** The replay view's URL: #replay, #replay?e=<encounter>&t=<seconds> (also reached from /replay, redirected). */

export interface ReplayRoute {
  encounter: string | null;
  t: number | null;
}

export function parseReplayHash(hash: string): ReplayRoute | null {
  const m = /^#\/?replay(?:\?(.*))?$/.exec(hash);
  if (m === null) return null;
  const q = new URLSearchParams(m[1] ?? "");
  const t = q.get("t");
  const tn = t === null || t.trim() === "" ? NaN : Number(t);
  return { encounter: q.get("e") || null, t: Number.isFinite(tn) ? tn : null };
}

export function replayHash(encounter: string, t: number): string {
  return `#replay?e=${encodeURIComponent(encounter)}&t=${t.toFixed(1)}`;
}
