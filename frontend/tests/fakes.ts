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

  readonly fetch = async (input: RequestInfo | URL, init: RequestInit = {}): Promise<Response> => {
    const sent = input instanceof Request ? input : new PageRequest(input, init);
    const url = new URL(sent.url);
    const text = await sent.text();
    const request: Received = {
      method: sent.method,
      path: url.pathname + url.search,
      headers: Object.fromEntries(sent.headers.entries()),
      body: text === "" ? undefined : (JSON.parse(text) as unknown),
    };
    this.received.push(request);
    const answer = this.handler(request);
    if (answer === "no answer") throw new TypeError("Failed to fetch");
    const type = answer.status >= 400 ? "application/problem+json" : "application/json";
    const body = answer.body === undefined ? null : JSON.stringify(answer.body);
    return new Response(body, { status: answer.status, headers: { "Content-Type": type } });
  };

  /** The requests to ``path`` (by method and path), in the order they were made. */
  to(method: string, path: string): Received[] {
    return this.received.filter((r) => r.method === method && r.path === path);
  }
}

/** The page's origin: a path the page fetches is relative to it. */
export const ORIGIN = "http://station.test";

/** A Request that, like a page's, reads a path as relative to the page's origin. */
export class PageRequest extends Request {
  constructor(input: RequestInfo | URL, init?: RequestInit) {
    super(typeof input === "string" && input.startsWith("/") ? new URL(input, ORIGIN) : input, init);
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
  vi.stubGlobal("Request", PageRequest);
  return { storage, server, window };
}
