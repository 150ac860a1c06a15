// The offline queue (src/queue.ts): the order entries are sent in, the versions and the
// Queue-Predecessor chain they name, what a refusal does to later entries, retries, and the
// queue kept in localStorage under demoshape.pending. Each test loads a fresh copy of the
// module over a fake storage, window and fetch, with vitest's fake clock and timers.

import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import type * as QueueModule from "../src/queue";
import { FakeServer, type FakeStorage, installBrowser } from "./fakes";
import { StudyServer } from "./study-server";

type Queue = typeof QueueModule;

const QUEUE_KEY = "demoshape.pending";
const STATION_NAME = /^station [0-9a-f]{4}$/;
const THROWS = "/api/participants/7/demonstrations";
const REFUSALS = "/api/participants/7/refused-entries";
const typed: QueueModule.Typed = {
  instruction: { state: "block", step_index: 2, demonstration_number: 1 },
  robotPosition: 1.25,
  valid: true,
};

let queue: Queue;
let storage: FakeStorage;
let fake: FakeServer;
let server: StudyServer;
let browser: ReturnType<typeof installBrowser>;

/** Load src/queue.ts afresh (its module state too) over the fakes, as a page load does. */
async function load(): Promise<Queue> {
  vi.resetModules();
  return await import("../src/queue");
}

function stored(): QueueModule.Pending[] {
  return JSON.parse(storage.getItem(QUEUE_KEY) ?? "null") as QueueModule.Pending[];
}

beforeEach(async () => {
  vi.useFakeTimers({ now: new Date("2026-03-02T10:00:00Z") });
  server = new StudyServer({ 7: 5, 8: 40 });
  fake = new FakeServer(server.handle);
  browser = installBrowser(undefined, fake);
  storage = browser.storage;
  queue = await load();
});

afterEach(() => {
  vi.useRealTimers();
});

describe("enqueue", () => {
  it("keeps the entry in localStorage before anything is sent", () => {
    const entry = queue.enqueue(7, 0.85, 5, typed);
    expect(fake.received).toHaveLength(0);
    expect(stored()).toEqual([entry]);
    expect(entry).toMatchObject({
      participantId: 7,
      landing_distance_m: 0.85,
      expectedVersion: 5,
      predecessor: null,
      typedUnder: typed.instruction,
      robotPosition: 1.25,
      valid: true,
      createdAt: "2026-03-02T10:00:00.000Z",
      lastError: null,
    });
    expect(entry).not.toHaveProperty("lateral_offset_m");
    expect(entry).not.toHaveProperty("movedByHand");
  });

  it("chains a participant's entries: each names the one before it and expects one version more", () => {
    const [a, b, c] = [0.5, 0.6, 0.7].map((d) => queue.enqueue(7, d, 5, typed));
    const other = queue.enqueue(8, 1.1, 40, typed);
    expect([a?.predecessor, b?.predecessor, c?.predecessor]).toEqual([null, a?.key, b?.key]);
    expect([a?.expectedVersion, b?.expectedVersion, c?.expectedVersion]).toEqual([5, 6, 7]);
    expect(other).toMatchObject({ predecessor: null, expectedVersion: 40 });
    expect(new Set([a?.key, b?.key, c?.key, other.key]).size).toBe(4);
  });

  it("expects the newest version known, not an older one the page still shows", async () => {
    queue.enqueue(7, 0.5, 5, typed);
    await queue.flush();
    // The send answered version 6; a throw typed on the page still at 5 expects 6.
    expect(queue.enqueue(7, 0.6, 5, typed).expectedVersion).toBe(6);
    queue.knowVersion(7, 3);
    expect(queue.enqueue(8, 0.6, 40, typed).expectedVersion).toBe(40);
    await queue.flush();
    expect(queue.enqueue(7, 0.7, 9, typed).expectedVersion).toBe(9);
  });

  it("keeps the lateral offset and a move by hand when given", async () => {
    const entry = queue.enqueue(7, 0.85, 5, { ...typed, movedByHand: true, robotPositionY: -0.2 }, -0.12);
    expect(entry).toMatchObject({ lateral_offset_m: -0.12, movedByHand: true, robotPositionY: -0.2 });
    await queue.flush();
    expect(fake.to("POST", THROWS)[0]?.body).toEqual({
      landing_distance_m: 0.85,
      lateral_offset_m: -0.12,
      robot_moved_by: "manual",
    });
  });
});

describe("flush", () => {
  it("sends the entries in the order typed, each placed by its key, version and predecessor", async () => {
    const entries = [0.5, 0.6, 0.7].map((d) => queue.enqueue(7, d, 5, typed));
    const result = await queue.flush();
    const sent = fake.to("POST", THROWS);
    expect(sent.map((r) => r.body)).toEqual([
      { landing_distance_m: 0.5 },
      { landing_distance_m: 0.6 },
      { landing_distance_m: 0.7 },
    ]);
    expect(sent.map((r) => r.headers["idempotency-key"])).toEqual(entries.map((e) => e.key));
    expect(sent.map((r) => r.headers["queue-predecessor"])).toEqual(["none", entries[0]?.key, entries[1]?.key]);
    expect(sent.map((r) => r.headers["if-match"])).toEqual(['"5"', '"6"', '"7"']);
    expect([...server.stored.keys()]).toEqual(entries.map((e) => e.key));
    expect(result.sent.map((s) => s.version)).toEqual([6, 7, 8]);
    expect(result).toMatchObject({ rejected: [], waiting: 0 });
    expect(stored()).toEqual([]);
  });

  it("sends entries queued during a pass in the same pass", async () => {
    queue.enqueue(7, 0.5, 5, typed);
    const pass = queue.flush();
    queue.enqueue(7, 0.6, 5, typed);
    expect((await pass).sent).toHaveLength(2);
    expect(server.versions.get(7)).toBe(7);
  });

  it("shares one pass between concurrent calls, so nothing is sent twice", async () => {
    queue.enqueue(7, 0.5, 5, typed);
    const [first, second] = [queue.flush(), queue.flush()];
    expect(second).toBe(first);
    await first;
    expect(fake.to("POST", THROWS)).toHaveLength(1);
  });

  it("refuses every later entry once one is refused, and records each refusal in order", async () => {
    const entries = [0.5, 0.6, 0.7].map((d) => queue.enqueue(7, d, 5, typed));
    server.versions.set(7, 6); // another station stored a throw meanwhile
    const result = await queue.flush();
    expect(server.stored.size).toBe(0);
    expect(fake.received.map((r) => `${r.method} ${r.path}`)).toEqual([
      `POST ${THROWS}`,
      `POST ${REFUSALS}`,
      `POST ${THROWS}`,
      `POST ${REFUSALS}`,
      `POST ${THROWS}`,
      `POST ${REFUSALS}`,
    ]);
    expect(result.rejected.map((r) => [r.entry.key, r.error.status])).toEqual([
      [entries[0]?.key, 412],
      [entries[1]?.key, 409],
      [entries[2]?.key, 409],
    ]);
    expect(server.refusals.map((r) => [r.key, r.status, r.reason])).toEqual([
      [entries[0]?.key, 412, "the session changed"],
      [entries[1]?.key, 409, "an earlier entry was refused"],
      [entries[2]?.key, 409, "an earlier entry was refused"],
    ]);
    expect(server.refusals[0]).toMatchObject({
      landing_distance_m: 0.5,
      robot_base_position_m: 1.25,
      instruction: typed.instruction,
      typed_at: "2026-03-02T10:00:00.000Z",
    });
    expect(stored()).toEqual([]);
  });

  it("names the fields in a refusal's reason", async () => {
    const entry = queue.enqueue(7, 9.5, 5, typed);
    server.refuse.add(entry.key);
    await queue.flush();
    expect(server.refusals[0]).toMatchObject({ status: 422, reason: "invalid throw: out of range" });
  });

  it("stores the entries before a refused one and refuses those after it", async () => {
    const entries = [0.5, 0.6, 0.7].map((d) => queue.enqueue(7, d, 5, typed));
    server.refuse.add(entries[1]?.key ?? "");
    const result = await queue.flush();
    expect([...server.stored.keys()]).toEqual([entries[0]?.key]);
    expect(result.rejected.map((r) => r.error.status)).toEqual([422, 409]);
  });

  it.each([
    ["the server is down (503)", "503", "Service Unavailable"],
    ["no answer", "no answer", "no answer from the server (TypeError: Failed to fetch)"],
  ] as const)("keeps the queue in order when %s, and retries it 2 s later", async (_, down, message) => {
    const entries = [0.5, 0.6].map((d) => queue.enqueue(7, d, 5, typed));
    server.down = down;
    const result = await queue.flush();
    expect(fake.to("POST", THROWS)).toHaveLength(1); // nothing after the first is tried
    expect(result).toMatchObject({ sent: [], rejected: [], waiting: 2 });
    expect(stored().map((e) => [e.key, e.lastError])).toEqual([
      [entries[0]?.key, message],
      [entries[1]?.key, null],
    ]);
    server.down = null;
    await vi.advanceTimersByTimeAsync(1999);
    expect(fake.to("POST", THROWS)).toHaveLength(1);
    await vi.advanceTimersByTimeAsync(1);
    expect([...server.stored.keys()]).toEqual(entries.map((e) => e.key));
    expect(stored()).toEqual([]);
  });

  it.each([401, 429])("keeps an entry answered %i and tries it again", async (status) => {
    queue.enqueue(7, 0.5, 5, typed);
    fake.handler = () => ({ status, body: { title: "no", status } });
    const result = await queue.flush();
    expect(result.waiting).toBe(1);
    expect(stored()[0]?.refusal).toBeUndefined();
    fake.handler = server.handle;
    await vi.advanceTimersByTimeAsync(2000);
    expect(server.stored.size).toBe(1);
  });

  it("retries once the browser is back online", async () => {
    queue.enqueue(7, 0.5, 5, typed);
    server.down = "no answer";
    await queue.flush();
    server.down = null;
    browser.window.dispatchEvent(new Event("online"));
    await vi.waitFor(() => expect(server.stored.size).toBe(1));
  });

  it("sends a retried throw with the same key, so the server stores it once", async () => {
    const entry = queue.enqueue(7, 0.5, 5, typed);
    // Stored, but the answer was lost on the way back.
    fake.handler = (request) => {
      server.handle(request);
      return "no answer";
    };
    await queue.flush();
    fake.handler = server.handle;
    await vi.advanceTimersByTimeAsync(2000);
    const keys = fake.to("POST", THROWS).map((r) => r.headers["idempotency-key"]);
    expect(keys).toEqual([entry.key, entry.key]);
    expect(server.versions.get(7)).toBe(6);
    expect(stored()).toEqual([]);
  });
});

describe("refusals", () => {
  it("refuses an entry of an older page that named no predecessor, without sending it", async () => {
    storage.setItem(
      QUEUE_KEY,
      JSON.stringify([{ key: "old", participantId: 7, landing_distance_m: 0.5, createdAt: "t", lastError: null }]),
    );
    await queue.flush();
    expect(fake.to("POST", THROWS)).toHaveLength(0);
    expect(server.refusals).toMatchObject([{ key: "old", status: 409, instruction: { state: "unknown" } }]);
    expect(String(server.refusals[0]?.reason)).toContain("did not name the entry before it");
  });

  it("keeps a refused entry marked until its refusal is recorded", async () => {
    queue.enqueue(7, 0.5, 5, typed);
    server.versions.set(7, 9);
    fake.handler = (request) => (request.path === REFUSALS ? { status: 503 } : server.handle(request));
    await queue.flush();
    expect(queue.unsent()).toEqual([]);
    expect(queue.refusedHere().map((e) => e.refusal)).toEqual([{ status: 412, reason: "the session changed" }]);
    fake.handler = server.handle;
    await vi.advanceTimersByTimeAsync(2000);
    expect(server.refusals).toHaveLength(1);
    expect(queue.pending()).toEqual([]);
  });

  it("keeps on this device a refusal the server will not record, until forgotten", async () => {
    const entry = queue.enqueue(7, 0.5, 5, typed);
    server.versions.set(7, 9);
    fake.handler = (request) =>
      request.path === REFUSALS
        ? { status: 404, body: { title: "Not Found", detail: "no such participant" } }
        : server.handle(request);
    await queue.flush();
    expect(queue.refusedHere()[0]?.refusal).toEqual({
      status: 412,
      reason: "the session changed",
      unrecorded: "no such participant",
    });
    const requests = fake.received.length;
    await queue.flush();
    await vi.advanceTimersByTimeAsync(10_000);
    expect(fake.received).toHaveLength(requests); // nothing left to send or record
    queue.forget(entry.key);
    expect(queue.pending()).toEqual([]);
  });

  it("forgets only refusals the server would not record", () => {
    const entry = queue.enqueue(7, 0.5, 5, typed);
    queue.forget(entry.key);
    expect(queue.pending()).toHaveLength(1);
  });

  it("records a refusal made here in its place: after the entries ahead of it are sent", async () => {
    const first = queue.enqueue(7, 0.5, 5, typed);
    const kept = queue.refuseHere(7, 0.6, 5, typed, "the step ended");
    expect(kept).toMatchObject({ predecessor: first.key, expectedVersion: 6, refusal: { status: 409 } });
    expect(queue.refusedHere()).toEqual([kept]);
    await queue.flush();
    expect(fake.received.map((r) => r.path)).toEqual([THROWS, REFUSALS]);
    expect(server.refusals[0]).toMatchObject({ key: kept.key, status: 409, reason: "the step ended" });
  });
});

describe("persistence", () => {
  it("keeps the queue across a reload of the page", async () => {
    const entries = [0.5, 0.6].map((d) => queue.enqueue(7, d, 5, typed));
    const reloaded = await load();
    expect(reloaded.pending()).toEqual(entries);
    await reloaded.flush();
    expect([...server.stored.keys()]).toEqual(entries.map((e) => e.key));
  });

  it.each([
    ["not JSON", "{"],
    ["not a list", '{"key": "x"}'],
  ])("reads a stored queue that is %s as empty", (_, text) => {
    storage.setItem(QUEUE_KEY, text);
    expect(queue.pending()).toEqual([]);
  });

  it("tells its listeners when another tab changes the queue, and not for other keys", () => {
    const listener = vi.fn();
    const stop = queue.onQueueChange(listener);
    browser.window.dispatchEvent(Object.assign(new Event("storage"), { key: "demoshape.token" }));
    expect(listener).not.toHaveBeenCalled();
    browser.window.dispatchEvent(Object.assign(new Event("storage"), { key: QUEUE_KEY }));
    expect(listener).toHaveBeenCalledTimes(1);
    stop();
    queue.enqueue(7, 0.5, 5, typed);
    expect(listener).toHaveBeenCalledTimes(1);
  });

  it("keeps this browser's station name", async () => {
    const name = queue.station();
    expect(name).toMatch(STATION_NAME);
    expect((await load()).station()).toBe(name);
  });
});
