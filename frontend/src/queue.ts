// Entries that could not be sent yet, kept in localStorage and retried with their
// Idempotency-Key: a retry of an entry the server did store is answered with the original.

import { ApiError, raw, type Submission } from "./api";

export interface Pending {
  key: string;
  participantId: number;
  landing_distance_m: number | null;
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
        headers: { "Idempotency-Key": entry.key },
        body: { landing_distance_m: entry.landing_distance_m },
      });
      result.sent.push((await response.json()) as Submission);
      update(entry.key, () => null);
    } catch (error) {
      const failure = error instanceof ApiError ? error : new ApiError(0, String(error));
      if (failure.network || failure.status >= 500 || failure.status === 401 || failure.status === 429) {
        // Keep it (and everything after it, to keep the order) and try again later.
        update(entry.key, (e) => ({ ...e, lastError: failure.message }));
        break;
      }
      // The server refused the entry itself (e.g. 409: the session moved on): drop it, tell.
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

/** Queue a throw (persisted before anything is sent), then try to send the queue. */
export function enqueue(participantId: number, distance: number | null): Pending {
  const entry: Pending = {
    key: newKey(),
    participantId,
    landing_distance_m: distance,
    createdAt: new Date().toISOString(),
    lastError: null,
  };
  save([...pending(), entry]);
  changed();
  return entry;
}

window.addEventListener("online", () => void flush());
