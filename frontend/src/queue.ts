// Entries that could not be sent yet, kept in localStorage and retried with their
// Idempotency-Key: a retry of an entry the server did store is answered with the original.
// Each carries the session version it was typed against (If-Match): if another station or
// tab acted on the participant meanwhile, the server refuses it (412) rather than storing a
// throw made under an instruction that no longer holds.

import { ApiError, ifMatch, raw, type DemonstrationIn, type Submission } from "./api";

export interface Pending {
  key: string;
  participantId: number;
  landing_distance_m: number | null;
  /** The session version this entry expects to find (absent in entries of older pages). */
  expectedVersion?: number;
  createdAt: string;
  lastError: string | null;
}

export interface Rejected {
  entry: Pending;
  error: ApiError;
}

const QUEUE_KEY = "demoshape.pending";

export function newKey(): string {
  if (typeof crypto.randomUUID === "function") return crypto.randomUUID();
  const bytes = crypto.getRandomValues(new Uint8Array(16));
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

export function pending(): Pending[] {
  try {
    const value: unknown = JSON.parse(localStorage.getItem(QUEUE_KEY) ?? "[]");
    return Array.isArray(value) ? (value as Pending[]) : [];
  } catch {
    return [];
  }
}

function save(entries: Pending[]): void {
  localStorage.setItem(QUEUE_KEY, JSON.stringify(entries));
}

function update(key: string, change: (entry: Pending) => Pending | null): void {
  // Re-read: another tab may have changed the queue meanwhile.
  const entries: Pending[] = [];
  for (const entry of pending()) {
    const changed = entry.key === key ? change(entry) : entry;
    if (changed !== null) entries.push(changed);
  }
  save(entries);
}

type Listener = () => void;
const listeners = new Set<Listener>();

export function onQueueChange(listener: Listener): () => void {
  listeners.add(listener);
  return () => listeners.delete(listener);
}

function changed(): void {
  for (const listener of listeners) listener();
}

window.addEventListener("storage", (event) => {
  if (event.key === QUEUE_KEY) changed();
});

export interface FlushResult {
  sent: Submission[];
  rejected: Rejected[];
  waiting: number;
}

let flushing: Promise<FlushResult> | null = null;
let retryTimer: number | undefined;

async function flushOnce(): Promise<FlushResult> {
  const result: FlushResult = { sent: [], rejected: [], waiting: 0 };
  for (;;) {
    // Re-read each time: entries queued during the pass are sent in the same pass.
    const entry = pending()[0];
    if (entry === undefined) break;
    try {
      const response = await raw(`/api/participants/${entry.participantId}/demonstrations`, {
        method: "POST",
        headers: { "Idempotency-Key": entry.key, ...(entry.expectedVersion === undefined ? {} : ifMatch(entry.expectedVersion)) },
        body: { landing_distance_m: entry.landing_distance_m } satisfies DemonstrationIn,
      });
      const submission = (await response.json()) as Submission;
      knowVersion(entry.participantId, submission.version);
      result.sent.push(submission);
      update(entry.key, () => null);
    } catch (error) {
      const failure = error instanceof ApiError ? error : new ApiError(0, String(error));
      if (failure.network || failure.status >= 500 || failure.status === 401 || failure.status === 429) {
        // Keep it (and everything after it, to keep the order) and try again later.
        update(entry.key, (e) => ({ ...e, lastError: failure.message }));
        break;
      }
      // The server refused the entry itself (409: the session's state moved on; 412: another
      // station acted first): drop it, tell.
      update(entry.key, () => null);
      result.rejected.push({ entry, error: failure });
    }
  }
  result.waiting = pending().length;
  changed();
  if (result.waiting > 0) scheduleRetry();
  return result;
}

function scheduleRetry(): void {
  window.clearTimeout(retryTimer);
  retryTimer = window.setTimeout(() => void flush(), 2000);
}

/** Send every waiting entry in order; concurrent calls share one pass. */
export function flush(): Promise<FlushResult> {
  if (flushing === null) {
    flushing = flushOnce().finally(() => {
      flushing = null;
    });
  }
  return flushing;
}

/** The newest session version of ``participantId`` this page knows: from a load or a send. */
const known = new Map<number, number>();

export function knowVersion(participantId: number, version: number): void {
  known.set(participantId, Math.max(version, known.get(participantId) ?? version));
}

/**
 * Queue a throw (persisted before anything is sent), then try to send the queue.
 * It expects the newest version known, advanced by one for each entry of this participant
 * still waiting ahead of it (every stored throw advances the version by one).
 */
export function enqueue(participantId: number, distance: number | null, version: number): Pending {
  knowVersion(participantId, version);
  const ahead = pending().filter((p) => p.participantId === participantId).length;
  const entry: Pending = {
    key: newKey(),
    participantId,
    landing_distance_m: distance,
    expectedVersion: (known.get(participantId) ?? version) + ahead,
    createdAt: new Date().toISOString(),
    lastError: null,
  };
  save([...pending(), entry]);
  changed();
  return entry;
}

window.addEventListener("online", () => void flush());
