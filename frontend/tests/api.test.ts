// The pages' REST client (src/api.ts over src/api-client.ts): the token as a Bearer header
// (none on the routes that take none), problem+json answers as ApiError, 401 signing out, no
// answer as status 0, the placing headers of a queued throw, and the export as a file.

import { beforeEach, describe, expect, it, vi } from "vitest";
import type * as ApiModule from "../src/api";
import { FakeServer, installBrowser } from "./fakes";

let module: typeof ApiModule;
let server: FakeServer;

beforeEach(async () => {
  server = new FakeServer(() => ({ status: 200, body: [] }));
  installBrowser(undefined, server);
  vi.resetModules();
  module = await import("../src/api");
});

describe("requests", () => {
  it("sends the token as a Bearer header, asking for JSON and nothing cached", async () => {
    module.setToken("t0k3n");
    await module.api.studies(true);
    expect(server.received).toMatchObject([
      {
        method: "GET",
        path: "/api/studies?include_archived=true",
        headers: { authorization: "Bearer t0k3n", accept: "application/json" },
      },
    ]);
    await module.api.studies();
    expect(server.received[1]?.path).toBe("/api/studies");
  });

  it("sends no token to the routes that take none", async () => {
    module.setToken("t0k3n");
    server.handler = () => ({ status: 200, body: { items: [] } });
    await module.api.questionnaire("abc");
    await module.api.login("ada", "pw");
    expect(server.received.map((r) => r.headers.authorization)).toEqual([undefined, undefined]);
    expect(server.received[1]).toMatchObject({
      method: "POST",
      path: "/api/auth/login",
      body: { username: "ada", password: "pw" },
    });
  });

  it("sends a body as JSON, and no Content-Type without one", async () => {
    module.setToken("t0k3n");
    await module.api.recording(7, true);
    await module.api.exclusion(7, false, "counted again");
    expect(server.received.map((r) => [r.method, r.path, r.headers["content-type"], r.body])).toEqual([
      ["POST", "/api/participants/7/robot/recording", undefined, undefined],
      ["DELETE", "/api/participants/7/questionnaire/exclusion", "application/json", { reason: "counted again" }],
    ]);
  });

  it("places a queued throw by its key, the version it expects and the entry before it", async () => {
    server.handler = () => ({ status: 201, body: { version: 13 } });
    const placed = { key: "k2", predecessor: "k1", expectedVersion: 12 };
    expect(await module.api.submit(7, placed, { landing_distance_m: 0.8 })).toEqual({ version: 13 });
    await module.api.submit(7, { key: "k3", predecessor: "none" }, { landing_distance_m: null });
    await module.api.step(7, 13, "pause", "a break");
    const [first, second, step] = server.received;
    expect(first?.headers).toMatchObject({ "idempotency-key": "k2", "queue-predecessor": "k1", "if-match": '"12"' });
    expect(second?.headers).toMatchObject({ "idempotency-key": "k3", "queue-predecessor": "none" });
    expect(second?.headers).not.toHaveProperty("if-match");
    expect(step).toMatchObject({
      path: "/api/participants/7/pause",
      headers: { "if-match": '"13"' },
      body: { reason: "a break" },
    });
  });
});

describe("answers", () => {
  it("throws a problem's detail and field errors as an ApiError", async () => {
    const errors = [{ field: "body.name", message: "too long" }];
    server.handler = () => ({
      status: 422,
      body: { title: "Unprocessable", status: 422, detail: "invalid study", errors },
    });
    const error = await module.api.createStudy({ preset: "paper-ballthrow" }).catch((e: unknown) => e);
    expect(error).toBeInstanceOf(module.ApiError);
    expect(error).toMatchObject({ status: 422, message: "invalid study", errors, network: false });
  });

  it("falls back on the title, then on the status line", async () => {
    server.handler = () => ({ status: 409, body: { title: "Conflict" } });
    await expect(module.api.study(1)).rejects.toMatchObject({ status: 409, message: "Conflict", errors: [] });
    server.handler = () => ({ status: 502 });
    await expect(module.api.study(1)).rejects.toMatchObject({ status: 502, message: "502 " });
  });

  it("signs out on a 401 from a route that needs the token, not from one that does not", async () => {
    const signOut = vi.fn();
    module.whenUnauthorised(signOut);
    server.handler = () => ({ status: 401, body: { title: "Unauthorized", detail: "the token expired" } });
    await expect(module.api.session(3)).rejects.toMatchObject({ status: 401, message: "the token expired" });
    expect(signOut).toHaveBeenCalledTimes(1);
    await expect(module.api.login("ada", "wrong")).rejects.toMatchObject({ status: 401 });
    expect(signOut).toHaveBeenCalledTimes(1);
  });

  it("throws status 0 when nothing answers", async () => {
    server.handler = () => "no answer";
    const error = await module.api.participants(1).catch((e: unknown) => e);
    expect(error).toMatchObject({
      status: 0,
      network: true,
      message: "no answer from the server (TypeError: Failed to fetch)",
    });
    expect((error as Error).cause).toBeInstanceOf(TypeError);
  });

  it("hands an export over as the file the server names", async () => {
    server.handler = () => ({ status: 200, body: "a,b" });
    const { file } = await module.api.exportFile(4, "csv");
    expect(server.received[0]).toMatchObject({ path: "/api/studies/4/export?format=csv", headers: { accept: "*/*" } });
    expect(await file.text()).toBe('"a,b"');
  });
});
