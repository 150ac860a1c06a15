// A study's rename and archive actions in the page's own dialog (never the browser's boxes).
// What the server refuses (a name another study has, a name of digits only) is shown in the
// dialog, at the field, and the dialog stays open with the name typed.

import { api, type Study } from "../api";
import { h, replace } from "../dom";
import { confirmAction } from "./confirm-dialog";
import { errorText } from "./forms";

/** "3 enrolled · 1 done · 1 withdrawn": the counts of the study listing. */
export function countsText(study: Study): string {
  const c = study.participants;
  return `${c.enrolled} enrolled · ${c.done} done · ${c.withdrawn} withdrawn`;
}

/** Ask for a new name in ``dialog``; the renamed study, or null when cancelled. */
export function renameStudy(dialog: HTMLDialogElement, study: Study): Promise<Study | null> {
  return new Promise((resolve) => {
    const input = h("input", {
      id: "rename-name",
      value: study.name,
      required: true,
      autocomplete: "off",
      maxlength: 200,
      "aria-describedby": "rename-help rename-error",
    });
    const error = h("p", { class: "error", role: "alert", id: "rename-error" });
    const save = h("button", { type: "submit", class: "primary", id: "rename-save" }, "Rename");
    const form = h(
      "form",
      { method: "dialog", novalidate: true },
      h("h2", { id: "dialog-title" }, `Rename study ${study.id}`),
      h("label", { for: "rename-name" }, "New name"),
      h(
        "p",
        { class: "muted", id: "rename-help" },
        "Unique among the studies, and not digits only (a number names a study by its id).",
      ),
      input,
      error,
      h(
        "div",
        { class: "row" },
        save,
        h("button", { type: "button", id: "rename-cancel", onclick: () => dialog.close() }, "Cancel"),
      ),
    );
    let renamed: Study | null = null;
    const refuse = (text: string): void => {
      error.textContent = text;
      input.setAttribute("aria-invalid", "true");
      save.disabled = false;
      input.focus();
    };
    form.addEventListener("submit", (event) => {
      event.preventDefault();
      const name = input.value.trim();
      if (!name) return refuse("Give the study a name");
      if (name === study.name) return dialog.close();
      save.disabled = true;
      api
        .updateStudy(study.id, { name })
        .then((changed) => {
          renamed = changed;
          dialog.close();
        })
        .catch((e: unknown) => refuse(errorText(e)));
    });
    dialog.addEventListener("close", () => resolve(renamed), { once: true });
    replace(dialog, form);
    dialog.showModal();
    input.select();
    input.focus();
  });
}

/** Archive ``study`` once confirmed in ``dialog``; the archived study, or null when cancelled. */
export async function archiveStudy(dialog: HTMLDialogElement, study: Study): Promise<Study | null> {
  const answer = await confirmAction(dialog, {
    title: `Archive “${study.name}”?`,
    text: "Nothing is deleted: its participants, throws and answers stay, and it can be exported and analysed. It leaves the list of studies and takes no enrolment until it is unarchived.",
    confirm: "Archive",
    cancel: "Keep it open",
  });
  return answer === null ? null : api.updateStudy(study.id, { archived: true });
}
