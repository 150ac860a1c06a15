// A thin client of the study server's REST API (errors are RFC 9457 problem+json).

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
  ) {
    super(message);
  }

  /** True when the request never got an answer (offline, server down). */
  get network(): boolean {
    return this.status === 0;
  }
}

export interface Task {
  id: string;
  label: string;
  direction: 1 | -1;
}

export interface Protocol {
  name: string;
  tasks: Task[];
  conditions: string[];
  demonstrations_per_block: number;
  feature: { name: string; unit: string; low: number; high: number; interval: number; plausible_max: number; tolerance?: number };
  target: { kind: string; counts: number[] | null };
  sigma_d: number;
  planner: { kind: string; objective: string; model_path: string | null; checksum: string | null };
  geometry: { natural_base_x: number; target_area_distance: number; travel_min: number; travel_max: number };
  familiarisation: { consecutive_valid: number; time_limit_s: number };
  questionnaire: {
    items: { id: string; text: string }[];
    scale_min: number;
    scale_max: number;
    low_label: string;
    high_label: string;
    after_condition: number;
  } | null;
  [key: string]: unknown;
}

export interface Study {
  id: number;
  name: string;
  created_at: string;
  protocol_version: number;
  protocol_checksum: string;
  protocol: Protocol;
  frozen: boolean;
}

export interface Participant {
  id: number;
  study_id: number;
  ordinal: number;
  code: string;
  condition_order: string[];
  task_order: string[];
  override_reason: string | null;
  questionnaire_order: string[];
  questionnaire_url: string;
  enrolled_at: string;
  state: string;
}

export interface Familiarisation {
  throws: number;
  consecutive_valid: number;
  needed: number;
  started_at: string | null;
  elapsed_s: number;
  time_limit_s: number;
  ended: string | null;
}

export interface PlannerBelief {
  bias_mean: number;
  bias_sd: number;
  spread_mean: number;
  spread_sd: number;
  observations: number;
}

export interface Instruction {
  state: string;
  step_index: number | null;
  task: string | null;
  condition: string | null;
  demonstration_number: number | null;
  demonstrations_needed: number | null;
  counts: number[] | null;
  target_interval: number | null;
  target_interval_m: [number, number] | null;
  base_position_m: number | null;
  base_offset_m: number | null;
  move: "forward" | "backward" | "stay" | null;
  robot_to_target_m: number | null;
  clamped: boolean;
  planner_name: string | null;
  planner_checksum: string | null;
  familiarisation: Familiarisation | null;
  planner_belief?: PlannerBelief | null;
}

export interface Step {
  index: number;
  kind: string;
  task: string | null;
  condition: string | null;
  complete: boolean;
  valid: number;
  attempts: number;
}

export interface Session {
  participant_id: number;
  code: string;
  state: string;
  current_step: Step | null;
  steps: Step[];
  robot_base_position_m: number;
  next: Instruction;
  /** Advances with every write to the participant; sent back as If-Match. */
  version: number;
}

export interface Demonstration {
  id: number;
  participant_id: number;
  phase: string;
  task: string;
  condition: string | null;
  step_index: number;
  attempt: number;
  landing_distance_m: number | null;
  valid: boolean;
  interval: number | null;
  robot_base_position_m: number;
  created_at: string;
  voided_at: string | null;
  void_reason: string | null;
  replaces_id: number | null;
}

export interface Submission {
  demonstration: Demonstration;
  next: Instruction;
  state: string;
  version: number;
}

/** The If-Match header of a write made from the session at ``version``. */
export function ifMatch(version: number): Record<string, string> {
  return { "If-Match": `"${version}"` };
}

export interface QuestionnaireView {
  participant_code: string;
  items: { id: string; text: string }[];
  scale_min: number;
  scale_max: number;
  low_label: string;
  high_label: string;
  open: boolean;
  submitted: boolean;
  answers: Record<string, number> | null;
}

export interface ExportParticipant {
  id: number;
  code: string;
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
    throw new ApiError(0, `no answer from the server (${String(error)})`);
  }
  if (response.status === 401 && options.auth !== false) onUnauthorised();
  if (!response.ok) throw await problem(response);
  return response;
}

export async function call<T>(path: string, options: RequestOptions = {}): Promise<T> {
  const response = await raw(path, options);
  return (await response.json()) as T;
}

export const api = {
  login: (username: string, password: string) =>
    call<{ token: string }>("/api/auth/login", { method: "POST", body: { username, password }, auth: false }),
  studies: () => call<Study[]>("/api/studies"),
  study: (id: number) => call<Study>(`/api/studies/${id}`),
  createStudy: (body: { preset: string } | { protocol: Protocol; name?: string }) =>
    call<Study>("/api/studies", { method: "POST", body }),
  participants: (studyId: number) => call<Participant[]>(`/api/studies/${studyId}/participants`),
  enrol: (studyId: number, body: Record<string, unknown>) =>
    call<Participant>(`/api/studies/${studyId}/participants`, { method: "POST", body }),
  exportJson: (studyId: number) => call<ExportJson>(`/api/studies/${studyId}/export?format=json`),
  analysis: (studyId: number) => call<StudyAnalysis>(`/api/studies/${studyId}/analysis`),
  participant: (id: number) => call<Participant>(`/api/participants/${id}`),
  session: (id: number) => call<Session>(`/api/participants/${id}/session`),
  demonstrations: (id: number) => call<Demonstration[]>(`/api/participants/${id}/demonstrations`),
  correct: (id: number, version: number, demonstrationId: number, reason: string, reEnter: number | null | undefined) =>
    call<Submission>(`/api/participants/${id}/demonstrations/${demonstrationId}/correction`, {
      method: "POST",
      headers: ifMatch(version),
      body: reEnter === undefined ? { reason } : { reason, re_enter: { landing_distance_m: reEnter } },
    }),
  step: (id: number, version: number, action: "familiarisation/end" | "pause" | "resume" | "withdraw", reason?: string) =>
    call<Session>(`/api/participants/${id}/${action}`, {
      method: "POST",
      headers: ifMatch(version),
      body: reason === undefined ? {} : { reason },
    }),
  questionnaire: (token: string) => call<QuestionnaireView>(`/api/questionnaire/${token}`, { auth: false }),
  answer: (token: string, answers: Record<string, number>) =>
    call<QuestionnaireView>(`/api/questionnaire/${token}`, { method: "POST", body: { answers }, auth: false }),
};
