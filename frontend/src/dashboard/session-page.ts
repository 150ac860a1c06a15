// What the sections of the run-a-session page share: the study, the page's elements, the last
// load from the server, and the small questions every section asks of it.

import { ApiError, type Demonstration, type Participant, type Session, type Study } from "../api";
import { pending } from "../queue";
import type { Limits } from "../validate";

/** One load from the server: the session, its participant and demonstrations. */
export interface State {
  session: Session;
  participant: Participant;
  demonstrations: Demonstration[];
  fetchedAt: number;
}

/** The page's elements: they stay, and are re-filled, so the input keeps focus and text. */
export interface Skeleton {
  progress: HTMLElement;
  instruction: HTMLElement;
  input: HTMLInputElement;
  help: HTMLParagraphElement;
  record: HTMLButtonElement;
  invalid: HTMLButtonElement;
  feedback: HTMLParagraphElement;
  form: HTMLFormElement;
  familiarisation: HTMLElement;
  chart: HTMLElement;
  belief: HTMLElement;
  entries: HTMLElement;
  questionnaire: HTMLElement;
  controls: HTMLElement;
  unsent: HTMLParagraphElement;
  dialog: HTMLDialogElement;
}

export interface Page {
  readonly participantId: number;
  readonly study: Study;
  readonly limits: Limits;
  /** The feature's intervals, and their n + 1 edges in metres. */
  readonly n: number;
  readonly edges: number[];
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

export function errorText(error: unknown): string {
  if (error instanceof ApiError) {
    const fields = error.errors.map((e) => e.message).join("; ");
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

/** How many of this participant's throws wait in the queue. */
export function unsentCount(page: Page): number {
  return pending().filter((p) => p.participantId === page.participantId).length;
}
