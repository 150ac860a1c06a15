// Entries that could not be sent yet, kept in localStorage and retried with their
// Idempotency-Key: a retry of an entry the server did store is answered with the original.
// Each carries the session version it was typed against (If-Match): if another station or
// tab acted on the participant meanwhile, the server refuses it (412) rather than storing a
// throw made under an instruction that no longer holds. Each also names the participant's
// entry queued before it (Queue-Predecessor: its key, or none), and the server stores it only
// if that one was stored: once an entry is refused, every later one is refused too (409, "an
// earlier entry was refused"), so none is stored after a write it did not see, and they are
// all kept, in the order typed, under Not stored.
//
// An entry leaves the queue only once the server has stored it or holds its refusal. A refusal
// (a 4xx other than 401 and 429) is recorded on the server with the value (over two features
// the lateral offset too), the instruction and the robot position it was typed under, where
// every station lists it as "Not stored" until the experimenter re-enters or dismisses it;
// until that record is accepted the entry stays here, marked refused. 401 keeps the entry
// (and asks for sign-in); 429, 5xx and no answer keep it and retry. The station refuses an
// entry itself when it cannot be sent as typed (see ``refuseHere``): it is kept the same way.

import { ApiError, api, type Placement, type ShownInstruction, type Submission, type SubmissionIn } from "./api";

export interface Refusal {
  status: number;
  reason: string;
  /** Set when the server would not take the refusal's record either (kept on this device). */
  unrecorded?: string;
}

export interface Pending {
  key: string;
  participantId: number;
  landing_distance_m: number | null;
  /** Over two features, the lateral offset (absent over one, and in older pages' entries). */
  lateral_offset_m?: number | null;
  /** The session version this entry expects to find (absent in entries of older pages). */
  expectedVersion?: number;
  /** The key of this participant's entry queued before it, null when none was (absent in
   * entries of older pages, which are then refused: their place in the queue is unknown). */
  predecessor?: string | null;
  /** What the station showed when it was typed, and where the robot stood then. */
  typedUnder?: ShownInstruction;
  robotPosition?: number | null;
  /** Over two features, where the robot stood sideways (absent over one). */
  robotPositionY?: number | null;
  /** Whether the value lies in the protocol's valid area (counted towards the step's end). */
  valid?: boolean;
  /** The experimenter moved the robot by hand to where it stood for this throw. */
  movedByHand?: boolean;
  createdAt: string;
  lastError: string | null;
  /** The server refused to store it; the entry waits for that refusal to be recorded. */
  refusal?: Refusal;
}

export interface Rejected {
  entry: Pending;
  error: ApiError;
}

const QUEUE_KEY = "demoshape.pending";
/** Why an entry of an older page, which named no entry before it, is not sent. */
const UNPLACED =
  "queued by an older version of this page, which did not name the entry before it: it may follow a refused one";
const STATION_KEY = "demoshape.station";

export function newKey(): string {
  if (typeof crypto.randomUUID === "function") return crypto.randomUUID();
  const bytes = crypto.getRandomValues(new Uint8Array(16));
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

/** This browser's name for the refusals it records (kept, so it stays the same station). */
export function station(): string {
  let name = localStorage.getItem(STATION_KEY);
  if (name === null) {
    name = `station ${newKey().slice(0, 4)}`;
    localStorage.setItem(STATION_KEY, name);
  }
  return name;
}

export function pending(): Pending[] {
  try {
    const value: unknown = JSON.parse(localStorage.getItem(QUEUE_KEY) ?? "[]");
    return Array.isArray(value) ? (value as Pending[]) : [];
  } catch {
    return [];
  }
}

/** Entries still to be sent (not refused). */
export function unsent(): Pending[] {
  return pending().filter((p) => p.refusal === undefined);
}

/** Refused entries whose refusal the server does not hold yet. */
export function refusedHere(): Pending[] {
  return pending().filter((p) => p.refusal !== undefined);
}

function save(entries: Pending[]): void {
  localStorage.setItem(QUEUE_KEY, JSON.stringify(entries));
}

function rewrite(change: (entry: Pending) => Pending | null): void {
  // Re-read: another tab may have changed the queue meanwhile.
  const entries: Pending[] = [];
  for (const entry of pending()) {
    const kept = change(entry);
    if (kept !== null) entries.push(kept);
  }
  save(entries);
}

function update(key: string, change: (entry: Pending) => Pending | null): void {
  rewrite((entry) => (entry.key === key ? change(entry) : entry));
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

function asApiError(error: unknown): ApiError {
  return error instanceof ApiError ? error : new ApiError(0, String(error));
}

/** Whether the answer leaves the entry queued, to be sent again (no answer, 401, 429, 5xx). */
function retried(failure: ApiError): boolean {
  return failure.network || failure.status >= 500 || failure.status === 401 || failure.status === 429;
}

function reasonOf(failure: ApiError): string {
  const fields = failure.errors.map((e) => e.message).join("; ");
  return (fields ? `${failure.message}: ${fields}` : failure.message) || `answered ${failure.status}`;
}

/** Mark ``key`` refused (kept, until the server holds the refusal: the pass's next step). */
function markRefused(key: string, refusal: Refusal): void {
  update(key, (e) => ({ ...e, refusal, lastError: null }));
}

/** What places an entry: its key, the version it expects, the entry before it. */
function placing(entry: Pending & { predecessor: string | null }): Placement {
  return {
    key: entry.key,
    predecessor: entry.predecessor ?? "none",
    ...(entry.expectedVersion === undefined ? {} : { expectedVersion: entry.expectedVersion }),
  };
}

async function submit(entry: Pending, result: FlushResult): Promise<"next" | "stop"> {
  const predecessor = entry.predecessor;
  if (predecessor === undefined) {
    markRefused(entry.key, { status: 409, reason: UNPLACED });
    return "next";
  }
  try {
    const body: SubmissionIn = {
      landing_distance_m: entry.landing_distance_m,
      ...(entry.lateral_offset_m === undefined ? {} : { lateral_offset_m: entry.lateral_offset_m }),
      ...(entry.movedByHand === true ? { robot_moved_by: "manual" } : {}),
    };
    const submission: Submission = await api.submit(entry.participantId, placing({ ...entry, predecessor }), body);
    knowVersion(entry.participantId, submission.version);
    result.sent.push(submission);
    update(entry.key, () => null);
    return "next";
  } catch (error) {
    const failure = asApiError(error);
    if (retried(failure)) {
      // Keep it (and everything after it, to keep the order) and try again later.
      update(entry.key, (e) => ({ ...e, lastError: failure.message }));
      return "stop";
    }
    // Refused: every later entry of this participant names it, and is refused in turn.
    markRefused(entry.key, { status: failure.status, reason: reasonOf(failure) });
    result.rejected.push({ entry, error: failure });
    return "next";
  }
}

async function recordRefusal(entry: Pending & { refusal: Refusal }): Promise<"next" | "stop"> {
  try {
    await api.recordRefusal(entry.participantId, {
      key: entry.key,
      landing_distance_m: entry.landing_distance_m,
      robot_base_position_m: entry.robotPosition ?? null,
      ...(entry.lateral_offset_m === undefined ? {} : { lateral_offset_m: entry.lateral_offset_m }),
      ...(entry.robotPositionY === undefined ? {} : { robot_base_position_y_m: entry.robotPositionY }),
      instruction: entry.typedUnder ?? { state: "unknown" },
      station: station(),
      status: entry.refusal.status,
      reason: entry.refusal.reason,
      typed_at: entry.createdAt,
    });
    update(entry.key, () => null);
    return "next";
  } catch (error) {
    const failure = asApiError(error);
    if (retried(failure)) {
      update(entry.key, (e) => ({ ...e, lastError: failure.message }));
      return "stop";
    }
    // The server will not hold this refusal (the participant is gone, say): it stays here.
    update(entry.key, (e) => ({ ...e, refusal: { ...entry.refusal, unrecorded: reasonOf(failure) } }));
    return "next";
  }
}

async function flushOnce(): Promise<FlushResult> {
  const result: FlushResult = { sent: [], rejected: [], waiting: 0 };
  while (true) {
    // Re-read each time: entries queued during the pass are sent in the same pass.
    const entry = pending().find((e) => e.refusal?.unrecorded === undefined);
    if (entry === undefined) break;
    const refusal = entry.refusal;
    const step = refusal === undefined ? await submit(entry, result) : await recordRefusal({ ...entry, refusal });
    if (step === "stop") break;
  }
  result.waiting = unsent().length;
  changed();
  if (pending().some((e) => e.refusal?.unrecorded === undefined)) scheduleRetry();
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

/** Forget a refused entry the server would not hold, once the experimenter has seen it. */
export function forget(key: string): void {
  update(key, (e) => (e.refusal?.unrecorded === undefined ? e : null));
  changed();
}

/** The newest session version of ``participantId`` this page knows: from a load or a send. */
const known = new Map<number, number>();

export function knowVersion(participantId: number, version: number): void {
  known.set(participantId, Math.max(version, known.get(participantId) ?? version));
}

/** What a throw is typed under: the instruction shown, where the robot stood, whether valid. */
export interface Typed {
  instruction: ShownInstruction;
  robotPosition: number | null;
  /** Over two features, where the robot stands sideways (absent over one). */
  robotPositionY?: number | null;
  valid: boolean;
  /** The experimenter moved the robot there by hand (sent as ``robot_moved_by: manual``). */
  movedByHand?: boolean;
}

function entryOf(
  participantId: number,
  distance: number | null,
  version: number,
  typed: Typed,
  lateral: number | null | undefined,
): Pending {
  knowVersion(participantId, version);
  const waiting = unsent().filter((p) => p.participantId === participantId);
  return {
    key: newKey(),
    participantId,
    landing_distance_m: distance,
    ...(lateral === undefined ? {} : { lateral_offset_m: lateral }),
    expectedVersion: (known.get(participantId) ?? version) + waiting.length,
    predecessor: waiting.at(-1)?.key ?? null,
    typedUnder: typed.instruction,
    robotPosition: typed.robotPosition,
    ...(typed.robotPositionY === undefined ? {} : { robotPositionY: typed.robotPositionY }),
    valid: typed.valid,
    ...(typed.movedByHand === true ? { movedByHand: true } : {}),
    createdAt: new Date().toISOString(),
    lastError: null,
  };
}

/**
 * Queue a throw (persisted before anything is sent), then try to send the queue.
 * It expects the newest version known, advanced by one for each entry of this participant
 * still waiting ahead of it (every stored throw advances the version by one), and names the
 * last of those (or none): the server stores it only after that one.
 */
export function enqueue(
  participantId: number,
  distance: number | null,
  version: number,
  typed: Typed,
  lateral?: number | null,
): Pending {
  const entry = entryOf(participantId, distance, version, typed, lateral);
  save([...pending(), entry]);
  changed();
  return entry;
}

/**
 * Keep a throw this station refuses to send as typed (``reason``), in its place in the queue:
 * it is listed under Not stored at once, survives a reload, and its refusal is recorded on the
 * server once the entries ahead of it are sent, so every station lists it.
 */
export function refuseHere(
  participantId: number,
  distance: number | null,
  version: number,
  typed: Typed,
  reason: string,
  lateral?: number | null,
): Pending {
  const entry = { ...entryOf(participantId, distance, version, typed, lateral), refusal: { status: 409, reason } };
  save([...pending(), entry]);
  changed();
  return entry;
}

window.addEventListener("online", () => void flush());
