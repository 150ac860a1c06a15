// A study's planner while its exact policy is solved off the request path: what the studies
// list, the study page and the session page say, and the study page's notice that asks again
// after the server's retry_after_s until the planner is ready.

import { api, type Instruction, type PlannerStatus, type Study } from "../api";
import { h, replace } from "../dom";

/** The planner column of the studies list: its kind, and its state unless ready. */
export function plannerCell(study: Study): string {
  const kind = study.protocol.planner.kind;
  if (study.planner.state === "solving") return `${kind} (being solved)`;
  if (study.planner.state === "failed") return `${kind} (failed)`;
  return kind;
}

/** What a waiting active block (or a study) tells the experimenter about its planner. */
export function plannerText(status: PlannerStatus): string {
  if (status.state === "solving") {
    return `The planner's exact policy is being solved off the request path: the active blocks wait until it is ready (checked again every ${status.retry_after_s ?? 5} s); familiarisation and natural blocks run as usual.`;
  }
  if (status.state === "failed")
    return `The planner's exact policy could not be solved: ${status.detail ?? "no reason given"}. The active blocks cannot run; restarting the server tries the solve again.`;
  return "The planner is ready.";
}

function fill(notice: HTMLElement, status: PlannerStatus): void {
  notice.hidden = status.state === "ready" && notice.dataset.waited !== "true";
  notice.className =
    status.state === "failed" ? "notice notice-warn" : status.state === "solving" ? "notice" : "notice notice-ok";
  if (status.state !== "ready") notice.dataset.waited = "true";
  replace(
    notice,
    h(
      "strong",
      {},
      status.state === "ready"
        ? "Planner ready. "
        : status.state === "solving"
          ? "Planner being solved. "
          : "Planner failed. ",
    ),
    plannerText(status),
  );
}

/**
 * The study page's notice of its planner's state (hidden while ready); while solving it asks
 * the server again after retry_after_s and says so when the planner is ready. ``stop`` ends it.
 */
export function plannerNotice(study: Study): { notice: HTMLElement; stop: () => void } {
  const notice = h("p", { id: "planner-state", role: "status", "aria-live": "polite" });
  let timer: number | undefined;
  const show = (status: PlannerStatus): void => {
    fill(notice, status);
    if (status.state === "solving") timer = window.setTimeout(ask, (status.retry_after_s ?? 5) * 1000);
  };
  const ask = (): void => {
    api
      .study(study.id)
      .then((s) => show(s.planner))
      .catch(() => show(study.planner));
  };
  show(study.planner);
  return { notice, stop: () => window.clearTimeout(timer) };
}

/** Why the session page takes no throw now: its active block waits for the planner (or null). */
export function plannerWait(next: Instruction | undefined): string | null {
  if (next?.planner === null || next?.planner === undefined) return null;
  return next.planner.state === "solving"
    ? "waiting for the planner: its exact policy is being solved"
    : "the planner failed: this block cannot take throws";
}

/** The instruction of an active block waiting for its planner: no placement, and why. */
export function waitingInstruction(next: Instruction, status: PlannerStatus): HTMLElement[] {
  const task = next.task === null ? "" : ` · ${next.task} throwing`;
  return [
    h("p", { class: "kicker" }, `Active collection${task}`),
    h(
      "p",
      { class: "headline", id: "headline" },
      status.state === "solving" ? "Waiting for the planner" : "The planner failed",
    ),
    h("p", { class: "where", id: "planner-wait" }, plannerText(status)),
    h(
      "p",
      { class: "tell", id: "tell" },
      h("span", { class: "tell-label" }, "Tell the participant: "),
      status.state === "solving"
        ? "Please wait a moment: the robot is getting ready."
        : "The session is paused for now.",
    ),
  ];
}

const retries = new WeakMap<object, number>();

/** Stop asking again for ``page`` (it closes, or its planner is no longer being solved). */
export function stopRetrying(page: object): void {
  window.clearTimeout(retries.get(page));
  retries.delete(page);
}

/** While ``next`` waits for a planner being solved, load the page again after retry_after_s. */
export function retryWhileSolving(page: object, next: Instruction, load: () => Promise<void>): void {
  stopRetrying(page);
  if (next.planner?.state !== "solving") return;
  retries.set(
    page,
    window.setTimeout(() => void load(), (next.planner.retry_after_s ?? 5) * 1000),
  );
}
