// The announcement of a change of step: what was finished (a block's histogram and e_dev),
// what comes next and what to tell the participant, with the protocol's briefing when the next
// step is a block of a condition that has one (alone when the page opens on such a block with
// no throw yet). One key acknowledges it (Enter, Space or Escape); digits typed while it shows
// go to the entry field, kept there and never sent.

import type { Session } from "../api";
import { h, replace } from "../dom";
import { histogram } from "../histogram";
import type { Page } from "./session-page";
import { targetCounts } from "./session-sections";

/** A key that starts a typed distance. */
const DECIMAL_KEY = /^[0-9.,]$/;

type Step = Session["steps"][number];

/** The step finished (null: the page opened on ``next``) and the one now current. */
export interface StepChange {
  finished: Step | null;
  next: Step | null;
}

/** The protocol's briefing for the block ``step``, or null. */
export function briefingFor(page: Page, step: Step | null): string | null {
  if (step === null || step.kind !== "block" || step.condition === null || step.condition === undefined) return null;
  const briefings: Partial<Record<string, string>> = page.study.protocol.briefings ?? {};
  return briefings[step.condition] ?? null;
}

/** What changed between two loads of the session, or null when it is still on the same step. */
export function stepChange(before: Session | null, after: Session): StepChange | null {
  const was = before?.current_step ?? null;
  if (before === null || was === null || after.state === "withdrawn") return null;
  if (after.current_step?.index === was.index) return null;
  const finished = after.steps.find((s) => s.index === was.index) ?? was;
  return { finished, next: after.current_step };
}

function stepName(step: Step): string {
  if (step.kind === "familiarisation") return `Familiarisation · ${step.task ?? ""} throwing`;
  if (step.kind === "block") return `${step.condition ?? ""} collection · ${step.task ?? ""} throwing`;
  return "The questionnaire";
}

/** What the experimenter tells the participant as the next step starts (the briefing apart). */
function toTell(previous: Step | null, next: Step | null, page: Page): string[] {
  if (next === null) return ["Thank the participant: the session is complete."];
  if (next.kind === "questionnaire") return ["Hand over the questionnaire (the link and QR code are on this page)."];
  const lines: string[] = [];
  if (previous !== null && next.task !== previous.task) lines.push(`Now throw ${next.task ?? ""}.`);
  if (next.kind === "familiarisation")
    lines.push(
      `Practice throws: try to land inside ${page.study.protocol.feature.low.toFixed(2)}–${page.study.protocol.feature.high.toFixed(2)} m.`,
    );
  else if (briefingFor(page, next) !== null) lines.push("Read the briefing above to the participant.");
  else if (next.condition === "active")
    lines.push("The robot may now move between throws: throw from where it stands.");
  else lines.push("The robot stays where it is: throw as you like.");
  return lines;
}

function finishedSummary(page: Page, finished: Step | null): HTMLElement[] {
  if (finished === null) return [];
  if (finished.kind !== "block" || finished.counts === null || finished.counts === undefined) {
    return [h("p", {}, `${finished.attempts} throw${finished.attempts === 1 ? "" : "s"}, ${finished.valid} valid.`)];
  }
  const target = targetCounts(page.study, page.n);
  return [
    h(
      "div",
      { class: "announce-chart" },
      histogram({
        edges: page.edges,
        counts: finished.counts,
        target,
        outside: finished.attempts - finished.valid,
        highlight: null,
      }),
    ),
    h(
      "p",
      { id: "announce-deviation" },
      `e_dev ${finished.deviation?.toFixed(3) ?? "—"} (0: exactly the target; ${finished.valid} valid of ${finished.attempts} throws)`,
    ),
  ];
}

/** Show the announcement of ``change``; ``acknowledged`` runs once it is dismissed. */
export function announce(page: Page, change: StepChange, acknowledged: () => void): void {
  const dialog = page.el.announce;
  const kept = h("p", { id: "announce-kept", class: "muted", "aria-live": "polite" });
  const next = change.next;
  const briefing = briefingFor(page, next);
  const ok = h(
    "button",
    { type: "submit", class: "primary big", id: "announce-ok" },
    briefing === null ? "Continue (Enter)" : "Briefing given: continue (Enter)",
  );
  const title =
    change.finished === null
      ? `Before this block: ${next === null ? "" : stepName(next)}`
      : `Finished: ${stepName(change.finished)}`;
  const form = h(
    "form",
    { method: "dialog" },
    h("h2", { id: "announce-title" }, title),
    ...finishedSummary(page, change.finished),
    change.finished === null
      ? null
      : h(
          "p",
          { class: "announce-next" },
          h("strong", {}, "Next: "),
          next === null ? "the session is complete" : stepName(next),
        ),
    briefing === null
      ? null
      : h(
          "section",
          { id: "announce-briefing", class: "briefing", "aria-labelledby": "briefing-title" },
          h("h3", { id: "briefing-title" }, "Briefing: read it to the participant"),
          h("p", { id: "briefing-text" }, briefing),
        ),
    h("p", {}, h("strong", {}, "Tell the participant: ")),
    h(
      "ul",
      { id: "announce-tell" },
      toTell(change.finished, next, page).map((line) => h("li", {}, line)),
    ),
    kept,
    h("div", { class: "row" }, ok),
  );
  replace(dialog, form);
  const input = page.el.input;
  const onKey = (event: KeyboardEvent): void => {
    const typed = DECIMAL_KEY.test(event.key) ? event.key : null;
    if (typed === null && event.key !== "Backspace") return;
    event.preventDefault();
    input.value = typed === null ? input.value.slice(0, -1) : input.value + typed;
    kept.textContent = input.value ? `Kept for the entry field: ${input.value}` : "";
  };
  dialog.addEventListener("keydown", onKey);
  dialog.addEventListener(
    "close",
    () => {
      dialog.removeEventListener("keydown", onKey);
      acknowledged();
    },
    { once: true },
  );
  dialog.showModal();
  ok.focus();
}
