// What the sections of the run-a-session page share: the study, the page's elements, the last
// load from the server, and the small questions every section asks of it.

import { ApiError, type Demonstration, type Participant, type RefusedEntry, type Session, type Study } from "../api";
import type { components } from "../api-schema";
import { type Pending, unsent } from "../queue";
import type { Limits } from "../validate";

/** One load from the server: the session, its participant, demonstrations and refusals. */
export interface State {
  session: Session;
  participant: Participant;
  demonstrations: Demonstration[];
  /** The participant's refused entries nobody has dealt with yet, from every station. */
  refused: RefusedEntry[];
  fetchedAt: number;
}

/** The page's elements: they stay, and are re-filled, so the input keeps focus and text. */
export interface Skeleton {
  progress: HTMLElement;
  instruction: HTMLElement;
  input: HTMLInputElement;
  help: HTMLParagraphElement;
  /** The lateral offset's field, over two features (else null). */
  lateralInput: HTMLInputElement | null;
  lateralHelp: HTMLParagraphElement | null;
  record: HTMLButtonElement;
  invalid: HTMLButtonElement;
  feedback: HTMLParagraphElement;
  /** Why the form takes no more throws while entries wait for the server. */
  wait: HTMLParagraphElement;
  form: HTMLFormElement;
  familiarisation: HTMLElement;
  chart: HTMLElement;
  belief: HTMLElement;
  entries: HTMLElement;
  questionnaire: HTMLElement;
  controls: HTMLElement;
  unsent: HTMLParagraphElement;
  notStored: HTMLElement;
  dialog: HTMLDialogElement;
  /** The announcement of a change of step, acknowledged with one key. */
  announce: HTMLDialogElement;
}

export interface Page {
  readonly participantId: number;
  readonly study: Study;
  readonly limits: Limits;
  /** The feature's intervals, and their n + 1 edges in metres. */
  readonly n: number;
  readonly edges: number[];
  /** A protocol over two features: the lateral offset's limits and intervals (else null). */
  readonly lateral: { limits: Limits; n: number } | null;
  readonly el: Skeleton;
  /** The last load; null until the first one. */
  state: State | null;
  loading: Promise<void> | null;
  /** The familiarisation's clock, ticking while its section shows. */
  timer: number | undefined;
  /** The questionnaire link the QR code shows. */
  qrFor: string | null;
  /** Fetch the session again and re-render (concurrent calls share one fetch). */
  readonly load: () => Promise<void>;
}

/** A step of the session as the progress list names it. */
export type Step = components["schemas"]["StepOut"];

/** A step's name: "practice · forward", "active · backward", "questionnaire". */
export function stepLabel(step: Step): string {
  if (step.kind === "block") return `${step.condition ?? ""} · ${step.task ?? ""}`;
  return step.kind === "familiarisation" ? `practice · ${step.task ?? ""}` : step.kind;
}

/** The session's step ``index`` by its number and name ("step 2, natural · forward"). */
export function stepName(s: State, index: number): string {
  const step = s.session.steps.find((st) => st.index === index);
  return `step ${index + 1}${step === undefined ? "" : `, ${stepLabel(step)}`}`;
}

/** An interval named by its range in metres (the API and exports number them from 0). */
export function intervalRange(edges: readonly number[], interval: number): string {
  const low = edges[interval];
  const high = edges[interval + 1];
  return low === undefined || high === undefined ? "—" : `${low.toFixed(2)}–${high.toFixed(2)} m`;
}

export function errorText(error: unknown): string {
  if (error instanceof ApiError) {
    const fields = error.errors
      .map((e) => e.message)
      .filter((m) => m !== error.message)
      .join("; ");
    return fields ? `${error.message}: ${fields}` : error.message;
  }
  return String(error);
}

/** The version the experimenter sees: what a correction or a step acts on (If-Match). */
export function version(page: Page): number {
  return page.state?.session.version ?? 0;
}

/** Show why an action failed, and reload: the server is the truth. */
export function failed(page: Page, error: unknown): void {
  page.el.feedback.textContent = errorText(error);
  void page.load();
}

/** Whether the session takes a throw now. */
export function accepting(page: Page): boolean {
  const state = page.state?.session.state;
  return state === "familiarisation" || state === "block";
}

/** This participant's throws waiting in the queue to be sent. */
export function unsentOf(page: Page): Pending[] {
  return unsent().filter((p) => p.participantId === page.participantId);
}

/** How many of this participant's throws wait in the queue. */
export function unsentCount(page: Page): number {
  return unsentOf(page).length;
}

/** Whether the familiarisation step in progress would end with the queued throws. */
function familiarisationEnds(page: Page, queued: Pending[]): boolean {
  const state = page.state;
  const f = state?.session.next.familiarisation;
  if (state === null || f === null || f === undefined) return false;
  if (f.started_at !== null && f.elapsed_s + (performance.now() - state.fetchedAt) / 1000 >= f.time_limit_s)
    return true;
  let run = f.consecutive_valid;
  for (const entry of queued) run = entry.valid === true ? run + 1 : 0;
  return run >= f.needed;
}

/** Why a throw typed in an active block before the server answered the one before it is not
 * sent: the robot's next position, the server's answer, was not known yet. */
export const POSITION_UNKNOWN =
  "typed before the server answered the throw before it, while the robot's next position was unknown";

/**
 * Whether a throw typed now goes under Not stored instead of being sent: in an active block
 * the robot's next position is the server's answer to the previous throw, so a throw typed
 * while that one waits is one the planner did not place (it is kept, never dropped).
 */
export function positionUnknown(page: Page): boolean {
  const session = page.state?.session;
  if (session === undefined || unsentCount(page) === 0) return false;
  return session.state === "block" && session.current_step?.condition === "active";
}

/**
 * Why the form stops sending throws while this participant's entries wait for the server, or
 * null. In an active block one throw may wait (:func:`positionUnknown`); elsewhere the robot
 * stays, and throws may wait up to the end of the current step (counted here from the
 * protocol's valid range).
 */
export function waitReason(page: Page): string | null {
  const queued = unsentOf(page);
  const session = page.state?.session;
  if (queued.length === 0 || session === undefined) return null;
  if (positionUnknown(page)) {
    return "waiting for the server: the robot's next position is unknown. A throw recorded now is kept under Not stored, not sent.";
  }
  const ends =
    session.state === "block"
      ? (session.current_step?.valid ?? 0) + queued.filter((e) => e.valid === true).length >=
        page.study.protocol.demonstrations_per_block
      : familiarisationEnds(page, queued);
  return ends ? "waiting for the server: the throws typed end this step" : null;
}
