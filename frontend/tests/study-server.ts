// A fake of the study server's rules for a participant's throws, as the queue relies on them:
// a throw is stored once per Idempotency-Key, only at the session version it names (If-Match,
// else 412) and only after the entry it names (Queue-Predecessor, else 409); a refusal is held
// once recorded. ``down`` answers 503 (or nothing) to every request.

import type { Answer, Received } from "./fakes";

const THROWS = /^\/api\/participants\/(\d+)\/demonstrations$/;
const REFUSALS = /^\/api\/participants\/(\d+)\/refused-entries$/;

export class StudyServer {
  /** Each participant's session version (every stored throw advances it by one). */
  readonly versions = new Map<number, number>();
  /** The stored throws' keys, in the order stored, and their answers. */
  readonly stored = new Map<string, { version: number; distance: unknown }>();
  /** The refusals recorded, in the order recorded. */
  readonly refusals: Record<string, unknown>[] = [];
  down: "503" | "no answer" | null = null;
  /** Refuse the throw with this key (422), as the server does with a value it will not take. */
  readonly refuse = new Set<string>();

  constructor(versions: Record<number, number>) {
    for (const [id, version] of Object.entries(versions)) this.versions.set(Number(id), version);
  }

  readonly handle = (request: Received): Answer => {
    if (this.down === "no answer") return "no answer";
    if (this.down === "503") return { status: 503, body: { title: "Service Unavailable", status: 503 } };
    const throwFor = THROWS.exec(request.path);
    if (throwFor && request.method === "POST") return this.submit(Number(throwFor[1]), request);
    if (REFUSALS.exec(request.path) && request.method === "POST") {
      this.refusals.push(request.body as Record<string, unknown>);
      return { status: 201, body: { id: this.refusals.length } };
    }
    return { status: 404, body: { title: "Not Found", status: 404 } };
  };

  private submit(participantId: number, request: Received): Answer {
    const key = request.headers["idempotency-key"] ?? "";
    const earlier = this.stored.get(key);
    if (earlier !== undefined) return { status: 201, body: { version: earlier.version } };
    const predecessor = request.headers["queue-predecessor"];
    if (predecessor !== "none" && (predecessor === undefined || !this.stored.has(predecessor))) {
      return { status: 409, body: { title: "Conflict", status: 409, detail: "an earlier entry was refused" } };
    }
    const version = this.versions.get(participantId) ?? 0;
    if (request.headers["if-match"] !== `"${version}"`) {
      return { status: 412, body: { title: "Precondition Failed", status: 412, detail: "the session changed" } };
    }
    if (this.refuse.has(key)) {
      const errors = [{ field: "landing_distance_m", message: "out of range" }];
      return { status: 422, body: { title: "Unprocessable", status: 422, detail: "invalid throw", errors } };
    }
    this.versions.set(participantId, version + 1);
    this.stored.set(key, {
      version: version + 1,
      distance: (request.body as { landing_distance_m: unknown }).landing_distance_m,
    });
    return { status: 201, body: { version: version + 1 } };
  }
}
