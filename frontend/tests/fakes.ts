// Stand-ins for what the page's modules take from the browser: localStorage, window (its events
// and timers) and fetch. The timers and the clock are vitest's fake ones, so nothing waits.

import { vi } from "vitest";

/** A Storage kept in a Map (what a reload of the page keeps). */
export class FakeStorage implements Storage {
  readonly items = new Map<string, string>();

  get length(): number {
    return this.items.size;
  }

  clear(): void {
    this.items.clear();
  }

  getItem(key: string): string | null {
    return this.items.get(key) ?? null;
  }

  key(index: number): string | null {
    return [...this.items.keys()][index] ?? null;
  }

  removeItem(key: string): void {
    this.items.delete(key);
  }

  setItem(key: string, value: string): void {
    this.items.set(key, String(value));
  }
}

/** One request as the fake server received it. */
export interface Received {
  method: string;
  path: string;
  headers: Record<string, string>;
  body: unknown;
}

/** What the fake server answers: a status and a JSON body, or a network failure. */
export type Answer = { status: number; body?: unknown } | "no answer";

export type Handler = (request: Received) => Answer;

/** A fetch that records each request and answers it with ``handler``. */
export class FakeServer {
  readonly received: Received[] = [];

  constructor(public handler: Handler) {}

  readonly fetch = (input: RequestInfo | URL, init: RequestInit = {}): Promise<Response> => {
    const headers = Object.fromEntries(new Headers(init.headers).entries());
    const body = typeof init.body === "string" ? (JSON.parse(init.body) as unknown) : undefined;
    const request: Received = { method: init.method ?? "GET", path: String(input), headers, body };
    this.received.push(request);
    const answer = this.handler(request);
    if (answer === "no answer") return Promise.reject(new TypeError("Failed to fetch"));
    const type = answer.status >= 400 ? "application/problem+json" : "application/json";
    const text = answer.body === undefined ? null : JSON.stringify(answer.body);
    return Promise.resolve(new Response(text, { status: answer.status, headers: { "Content-Type": type } }));
  };

  /** The requests to ``path`` (by method and path), in the order they were made. */
  to(method: string, path: string): Received[] {
    return this.received.filter((r) => r.method === method && r.path === path);
  }
}

/** A window with events and timers (vitest's fake timers once ``vi.useFakeTimers`` ran). */
export function fakeWindow(): Window {
  const target = new EventTarget() as EventTarget & Record<string, unknown>;
  target.setTimeout = (handler: () => void, ms?: number) => setTimeout(handler, ms);
  target.clearTimeout = (id?: ReturnType<typeof setTimeout>) => clearTimeout(id);
  return target as unknown as Window;
}

/** Install the fakes as the globals the modules read; returns them. */
export function installBrowser(storage = new FakeStorage(), server = new FakeServer(() => ({ status: 500 }))) {
  const window = fakeWindow();
  vi.stubGlobal("localStorage", storage);
  vi.stubGlobal("window", window);
  vi.stubGlobal("fetch", server.fetch);
  return { storage, server, window };
}
