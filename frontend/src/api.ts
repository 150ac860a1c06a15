// A thin client of the study server's REST API (errors are RFC 9457 problem+json). Its types are
// the generated ones of the server's OpenAPI document (api-schema.ts, `make api-types`).

import type { components } from "./api-schema";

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

type Schemas = components["schemas"];

/** A protocol as the server accepts it; fields with a server-side default may be left out. */
export type Protocol = Schemas["Protocol"];
export type Target = Schemas["Target"];
export type PlannerSpec = Schemas["PlannerSpec"];
/** The server types a study's stored protocol as a plain object; it is a validated protocol. */
export type Study = Omit<Schemas["StudyOut"], "protocol"> & { protocol: Protocol };
/** A study's planner: ready, being solved off the request path, or failed (with the reason). */
export type PlannerStatus = Schemas["PlannerStatusOut"];
export type StudyIn = Schemas["StudyIn"];
/** A rename and/or archiving (``archived: false`` unarchives). */
export type StudyPatch = Schemas["StudyPatchIn"];
export type Participant = Schemas["ParticipantOut"];
/** A participant with the demographics typed at enrolment (the list leaves them out). */
export type ParticipantDetail = Schemas["ParticipantDetailOut"];
export type ParticipantIn = Schemas["ParticipantIn"];
export type DemographicsIn = Schemas["DemographicsIn"];

/** The adaptive planner's belief, which the server types as a mapping of names to numbers. */
export interface PlannerBelief {
  bias_mean: number;
  bias_sd: number;
  spread_mean: number;
  spread_sd: number;
  observations: number;
}

export type Instruction = Omit<Schemas["InstructionOut"], "planner_belief"> & { planner_belief?: PlannerBelief | null };
/** ``version`` advances with every write to the participant; it is sent back as If-Match. */
export type Session = Omit<Schemas["SessionOut"], "next"> & { next: Instruction };
export type Demonstration = Schemas["DemonstrationOut"];
export type DemonstrationIn = Schemas["DemonstrationIn"];
export type SubmissionIn = Schemas["SubmissionIn"];
export type Submission = Schemas["SubmissionOut"];
/** The station's robot as a session shows it (null in a session: no robot attached). */
export type RobotStatus = Schemas["RobotOut"];
/** The robot attached to the station (``url`` null: none). */
export type StationRobot = Schemas["StationRobotOut"];
/** What a station showed when an entry was typed: kept with a refused entry. */
export type ShownInstruction = Schemas["ShownInstruction"];
export type RefusedEntryIn = Schemas["RefusedEntryIn"];
/** A queued entry the server refused, open until re-entered or dismissed. */
export type RefusedEntry = Schemas["RefusedEntryOut"];

export type QuestionnaireView = Schemas["QuestionnaireOut"];
/** A condition's briefing recorded as shown at the start of a block. */
export type Briefing = Schemas["BriefingOut"];
/** Whether a questionnaire answer is left out of the analysis, and every decision on it. */
export type Exclusion = Schemas["ExclusionOut"];

/** The If-Match header of a write made from the session at ``version``. */
export function ifMatch(version: number): Record<string, string> {
  return { "If-Match": `"${version}"` };
}

// The JSON export and the analysis are plain objects in the server's OpenAPI document (no
// response model), so their shapes are written out here.
export interface ExportParticipant {
  id: number;
  ordinal: number;
  code: string;
  /** The answer, whether it is excluded from the analysis now and every decision on it. */
  questionnaire: {
    submitted_at: string;
    excluded: boolean;
    exclusions: { excluded: boolean; reason: string; created_at: string }[];
  } | null;
  state: string;
  demonstrations: { phase: string; valid: boolean; voided_at: string | null }[];
}

export interface ExportJson {
  participants: ExportParticipant[];
}

export interface Summary {
  mean: number | null;
  sd: number | null;
  n: number;
}

/** A t-test natural vs active; a degenerate test has null statistics. */
export interface Comparison {
  t: number | null;
  df: number | null;
  p: number | null;
  cohens_d: number | null;
}

export interface TaskAnalysis {
  task: string;
  blocks: number;
  excluded_blocks: number;
  deviation: {
    deviations: Record<string, Record<string, number | null>>;
    summaries: Record<string, Summary>;
    paired_participants: number[];
    comparison: Comparison | null;
  } | null;
}

export interface ComparedGroups {
  summaries: Record<string, Summary>;
  comparison: Comparison | null;
}

/** GET /api/studies/{id}/analysis (participant keys are enrolment numbers as strings). */
export interface StudyAnalysis {
  participants: Record<string, string>;
  tasks: Record<string, TaskAnalysis>;
  questionnaire: (ComparedGroups & { item: string })[];
  /** How many questionnaire answers the analysis counts, and how many were excluded by hand. */
  questionnaire_answers: { analysed: number; excluded: number };
  bc: Record<string, Record<string, ComparedGroups>> | null;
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

async function problem(response: Response): Promise<ApiError> {
  let message = `${response.status} ${response.statusText}`;
  let errors: FieldError[] = [];
  try {
    const body = (await response.json()) as { title?: string; detail?: string; errors?: FieldError[] };
    message = body.detail ?? body.title ?? message;
    errors = body.errors ?? [];
  } catch {
    // not JSON: keep the status line
  }
  return new ApiError(response.status, message, errors);
}

export interface RequestOptions {
  method?: string;
  body?: unknown;
  headers?: Record<string, string>;
  auth?: boolean;
}

/** The raw response of an API call; throws ApiError on failure or a non-2xx answer. */
export async function raw(path: string, options: RequestOptions = {}): Promise<Response> {
  const headers: Record<string, string> = { Accept: "application/json", ...options.headers };
  const token = getToken();
  if (options.auth !== false && token !== null) headers.Authorization = `Bearer ${token}`;
  let body: string | undefined;
  if (options.body !== undefined) {
    headers["Content-Type"] = "application/json";
    body = JSON.stringify(options.body);
  }
  let response: Response;
  try {
    response = await fetch(path, { method: options.method ?? "GET", headers, body, cache: "no-store" });
  } catch (error) {
    throw new ApiError(0, `no answer from the server (${String(error)})`, [], { cause: error });
  }
  if (response.status === 401 && options.auth !== false) onUnauthorised();
  if (!response.ok) throw await problem(response);
  return response;
}

export async function call<T>(path: string, options: RequestOptions = {}): Promise<T> {
  const response = await raw(path, options);
  return (await response.json()) as T;
}

/** The steps the experimenter takes by hand, each a POST with an optional reason. */
type StepAction = "familiarisation/end" | "pause" | "resume" | "withdraw";

/** A voided throw typed again: its distance and, over two features, its lateral offset. */
export type ReEntry = Pick<Schemas["DemonstrationIn"], "landing_distance_m" | "lateral_offset_m">;

export const api = {
  login: (username: string, password: string) =>
    call<Schemas["TokenOut"]>("/api/auth/login", {
      method: "POST",
      body: { username, password } satisfies Schemas["LoginIn"],
      auth: false,
    }),
  /** Revokes the token this browser holds (the server forgets it at once). */
  logout: () => raw("/api/auth/logout", { method: "POST" }),
  /** The studies that are not archived; with ``includeArchived`` every study. */
  studies: (includeArchived = false) =>
    call<Study[]>(includeArchived ? "/api/studies?include_archived=true" : "/api/studies"),
  updateStudy: (id: number, body: StudyPatch) => call<Study>(`/api/studies/${id}`, { method: "PATCH", body }),
  study: (id: number) => call<Study>(`/api/studies/${id}`),
  createStudy: (body: StudyIn) => call<Study>("/api/studies", { method: "POST", body }),
  participants: (studyId: number) => call<Participant[]>(`/api/studies/${studyId}/participants`),
  enrol: (studyId: number, body: ParticipantIn) =>
    call<ParticipantDetail>(`/api/studies/${studyId}/participants`, { method: "POST", body }),
  exportJson: (studyId: number) => call<ExportJson>(`/api/studies/${studyId}/export?format=json`),
  analysis: (studyId: number) => call<StudyAnalysis>(`/api/studies/${studyId}/analysis`),
  participant: (id: number) => call<ParticipantDetail>(`/api/participants/${id}`),
  session: (id: number) => call<Session>(`/api/participants/${id}/session`),
  demonstrations: (id: number) => call<Demonstration[]>(`/api/participants/${id}/demonstrations`),
  correct: (id: number, version: number, demonstrationId: number, reason: string, reEnter: ReEntry | undefined) =>
    call<Submission>(`/api/participants/${id}/demonstrations/${demonstrationId}/correction`, {
      method: "POST",
      headers: ifMatch(version),
      body: (reEnter === undefined ? { reason } : { reason, re_enter: reEnter }) satisfies Schemas["CorrectionIn"],
    }),
  step: (id: number, version: number, action: StepAction, reason?: string) =>
    call<Session>(`/api/participants/${id}/${action}`, {
      method: "POST",
      headers: ifMatch(version),
      body: (reason === undefined ? {} : { reason }) satisfies Schemas["ReasonIn"],
    }),
  refusedEntries: (id: number) => call<RefusedEntry[]>(`/api/participants/${id}/refused-entries`),
  recordRefusal: (id: number, body: RefusedEntryIn) =>
    call<RefusedEntry>(`/api/participants/${id}/refused-entries`, { method: "POST", body }),
  dismissRefusal: (id: number, refusalId: number, reason: string) =>
    call<RefusedEntry>(`/api/participants/${id}/refused-entries/${refusalId}/dismissal`, {
      method: "POST",
      body: { reason } satisfies Schemas["DismissalIn"],
    }),
  /** Store a refused entry's throw, from where it was thrown, closing the refusal with it. */
  reEnter: (id: number, version: number, key: string, body: SubmissionIn) =>
    call<Submission>(`/api/participants/${id}/demonstrations`, {
      method: "POST",
      headers: { ...ifMatch(version), "Idempotency-Key": key },
      body,
    }),
  briefings: (id: number) => call<Briefing[]>(`/api/participants/${id}/briefings`),
  /** Record a block's briefing as shown (once: recording it again stores nothing). */
  recordBriefing: (id: number, stepIndex: number) =>
    call<Briefing>(`/api/participants/${id}/briefings`, {
      method: "POST",
      body: { step_index: stepIndex } satisfies Schemas["BriefingIn"],
    }),
  /** Exclude a questionnaire answer from the analysis (``exclude``), or count it again. */
  exclusion: (id: number, exclude: boolean, reason: string) =>
    call<Exclusion>(`/api/participants/${id}/questionnaire/exclusion`, {
      method: exclude ? "POST" : "DELETE",
      body: { reason } satisfies Schemas["ExclusionIn"],
    }),
  /** Start (``on``) or stop the station robot's kinesthetic recording of the session's next throw. */
  recording: (id: number, on: boolean) =>
    call<RobotStatus>(`/api/participants/${id}/robot/recording`, { method: on ? "POST" : "DELETE" }),
  /** The robot attached to the station; attaching replaces it, detaching releases it. */
  stationRobot: () => call<StationRobot>("/api/station/robot"),
  attachRobot: (url: string) =>
    call<StationRobot>("/api/station/robot", { method: "PUT", body: { url } satisfies Schemas["RobotAddressIn"] }),
  detachRobot: () => call<StationRobot>("/api/station/robot", { method: "DELETE" }),
  questionnaire: (token: string) => call<QuestionnaireView>(`/api/questionnaire/${token}`, { auth: false }),
  answer: (token: string, answers: Record<string, number>) =>
    call<QuestionnaireView>(`/api/questionnaire/${token}`, {
      method: "POST",
      body: { answers } satisfies Schemas["QuestionnaireIn"],
      auth: false,
    }),
};
