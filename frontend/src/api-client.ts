// The transport of the REST API: openapi-fetch clients typed by the generated `paths` of the
// server's OpenAPI document (api-schema.ts), so a path, parameter, header or field renamed on
// the server fails `tsc` here. The price of the library over a hand-written fetch: its answers
// are { data, error, response } records, which `answer` turns back into the value or a thrown
// ApiError (the RFC 9457 problem's detail and field errors, or status 0 when nothing answered).

import createClient, { type Middleware } from "openapi-fetch";
import type { paths } from "./api-schema";

export interface FieldError {
  field: string;
  message: string;
}

/** An error answer of the API, or a network failure (status 0). */
export class ApiError extends Error {
  constructor(
    readonly status: number,
    message: string,
    readonly errors: FieldError[] = [],
    options?: ErrorOptions,
  ) {
    super(message, options);
  }

  /** True when the request never got an answer (offline, server down). */
  get network(): boolean {
    return this.status === 0;
  }
}

const TOKEN_KEY = "demoshape.token";

export function getToken(): string | null {
  return localStorage.getItem(TOKEN_KEY);
}

export function setToken(token: string | null): void {
  if (token === null) localStorage.removeItem(TOKEN_KEY);
  else localStorage.setItem(TOKEN_KEY, token);
}

/** Called when the server answers 401 (the token is gone or wrong). */
let onUnauthorised: () => void = () => undefined;

export function whenUnauthorised(handler: () => void): void {
  onUnauthorised = handler;
}

/** The If-Match header's value for a write made from the session at ``version``. */
export function etag(version: number): string {
  return `"${version}"`;
}

function noAnswer(error: unknown): ApiError {
  return new ApiError(0, `no answer from the server (${String(error)})`, [], { cause: error });
}

/** A failed fetch (offline, server down) is an ApiError of status 0. */
const network: Middleware = {
  onError: ({ error }) => noAnswer(error),
};

/** The token of this browser as a Bearer token; a 401 answer calls the sign-out handler. */
const bearer: Middleware = {
  onRequest: ({ request }) => {
    const token = getToken();
    if (token !== null) request.headers.set("Authorization", `Bearer ${token}`);
    return request;
  },
  onResponse: ({ response }) => {
    if (response.status === 401) onUnauthorised();
    return response;
  },
};

function client() {
  return createClient<paths, "application/json">({ headers: { Accept: "application/json" }, cache: "no-store" });
}

/** The client of the routes that need a signed-in experimenter. */
export const signedIn = client();
signedIn.use(network, bearer);
/** The client of the routes that take no token (sign-in, the participant's questionnaire). */
export const tokenless = client();
tokenless.use(network);

interface Problem {
  title?: string;
  detail?: string;
  errors?: FieldError[];
}

function problem(response: Response, body: unknown): ApiError {
  const parsed: Problem = typeof body === "object" && body !== null ? body : {};
  const message = parsed.detail ?? parsed.title ?? `${response.status} ${response.statusText}`;
  return new ApiError(response.status, message, parsed.errors ?? []);
}

/** An openapi-fetch answer's data; a non-2xx answer throws its problem as an ApiError. */
export async function answer<T>(pending: Promise<{ data?: T; error?: unknown; response: Response }>): Promise<T> {
  const { data, error, response } = await pending;
  if (!response.ok) throw problem(response, error);
  return data as T;
}

/** A request to a path outside the API's document (the 3D page's), signed in like the rest. */
export async function outside(path: string, method: string): Promise<Response> {
  const headers: Record<string, string> = { Accept: "application/json" };
  const token = getToken();
  if (token !== null) headers.Authorization = `Bearer ${token}`;
  let response: Response;
  try {
    response = await fetch(path, { method, headers, cache: "no-store" });
  } catch (error) {
    throw noAnswer(error);
  }
  if (response.status === 401) onUnauthorised();
  if (!response.ok) throw problem(response, await response.json().catch(() => null));
  return response;
}
