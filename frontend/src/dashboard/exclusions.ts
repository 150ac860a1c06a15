// Questionnaire answers left out of the analysis: per participant who answered, whether the
// answer counts, and a button to exclude it (or count it again) with a reason typed in the
// page's dialog. Every decision is kept on the server; the answer itself stays in the exports.

import { api, type ExportParticipant, type StudyAnalysis } from "../api";
import { h } from "../dom";
import { confirmAction } from "./confirm-dialog";
import { errorText } from "./forms";

type Answered = ExportParticipant & { questionnaire: NonNullable<ExportParticipant["questionnaire"]> };

function lastReason(p: Answered): string {
  const last = p.questionnaire.exclusions.at(-1);
  return last === undefined ? "" : last.reason;
}

/** The button of participant ``id``: the page puts the focus back on it after a decision. */
export function exclusionButtonId(id: number): string {
  return `exclusion-${id}`;
}

function row(
  p: Answered,
  dialog: HTMLDialogElement,
  status: HTMLElement,
  decided: (focus: string) => void,
): HTMLElement {
  const excluded = p.questionnaire.excluded;
  const ask = async (): Promise<void> => {
    const reason = await confirmAction(dialog, {
      title: excluded ? `Count ${p.code}'s answer again?` : `Exclude ${p.code}'s answer from the analysis?`,
      text: excluded
        ? "The answer counts in the questionnaire analysis again. The exclusion stays recorded beside this decision."
        : "The answer is left out of the questionnaire analysis; it stays stored and in the exports with this reason.",
      confirm: excluded ? "Count it again" : "Exclude the answer",
      cancel: "Cancel",
      reason: "Reason (kept with the decision)",
    });
    if (reason === null) return;
    status.textContent = "Saving…";
    api
      .exclusion(p.id, !excluded, reason)
      .then(() => decided(exclusionButtonId(p.id)))
      .catch((e: unknown) => {
        status.textContent = errorText(e);
      });
  };
  const button = h(
    "button",
    { type: "button", id: exclusionButtonId(p.id), onclick: () => void ask() },
    excluded ? `Count ${p.code} again…` : `Exclude ${p.code}…`,
  );
  return h(
    "tr",
    { "data-participant": p.code },
    h("td", {}, p.ordinal),
    h("td", {}, h("code", {}, p.code)),
    h("td", {}, excluded ? `excluded: ${lastReason(p)}` : "counted"),
    h("td", {}, button),
  );
}

/** The questionnaire answers and their exclusions; ``decided`` reloads the page. */
export function exclusionsSection(
  participants: ExportParticipant[],
  analysis: StudyAnalysis,
  decided: (focus: string) => void,
): HTMLElement | null {
  const answered = participants.filter((p): p is Answered => p.questionnaire !== null);
  if (answered.length === 0) return null;
  const dialog = h("dialog", { id: "exclusion-dialog", "aria-labelledby": "dialog-title" });
  const status = h("p", { role: "status", "aria-live": "polite", class: "muted", id: "exclusion-status" });
  const counts = analysis.questionnaire_answers;
  return h(
    "section",
    { class: "card", "aria-labelledby": "answers-title", id: "answers" },
    h("h2", { id: "answers-title" }, "Questionnaire answers"),
    h(
      "p",
      { id: "answers-counted" },
      `${counts.analysed} answer${counts.analysed === 1 ? "" : "s"} analysed, ${counts.excluded} excluded by hand.`,
    ),
    h(
      "div",
      { class: "scroll", tabindex: "0", role: "region", "aria-label": "Questionnaire answers table" },
      h(
        "table",
        { class: "table", id: "answers-table" },
        h(
          "thead",
          {},
          h(
            "tr",
            {},
            h("th", {}, "#"),
            h("th", {}, "Code"),
            h("th", {}, "In the analysis"),
            h("th", {}, h("span", { class: "visually-hidden" }, "Decision")),
          ),
        ),
        h(
          "tbody",
          {},
          answered.map((p) => row(p, dialog, status, decided)),
        ),
      ),
    ),
    status,
    dialog,
  );
}
