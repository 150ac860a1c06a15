// A confirmation in the page's dialog (never the browser's own boxes): an action that cannot
// be undone says what it does and waits for a second, deliberate choice.

import { h, replace } from "../dom";

export interface Confirmation {
  title: string;
  text: string;
  confirm: string;
  cancel: string;
  /** The label of a required reason, when the action records one. */
  reason?: string;
}

/** Ask in ``dialog``: the reason typed ("" when none is asked), or null when cancelled. */
export function confirmAction(dialog: HTMLDialogElement, ask: Confirmation): Promise<string | null> {
  return new Promise((resolve) => {
    const reason =
      ask.reason === undefined ? null : h("input", { id: "confirm-reason", required: true, autocomplete: "off" });
    const error = h("p", { class: "error", role: "alert", id: "confirm-error" });
    const yes = h("button", { type: "submit", class: "danger", id: "confirm-yes" }, ask.confirm);
    const no = h("button", { type: "button", id: "confirm-no", onclick: () => dialog.close() }, ask.cancel);
    const form = h(
      "form",
      { method: "dialog", novalidate: true },
      h("h2", { id: "dialog-title" }, ask.title),
      h("p", { id: "confirm-text" }, ask.text),
      reason === null ? null : h("label", { for: "confirm-reason" }, ask.reason ?? ""),
      reason,
      error,
      h("div", { class: "row" }, yes, no),
    );
    // The error belongs to the empty field: typing a reason clears it.
    reason?.addEventListener("input", () => {
      error.textContent = "";
    });
    let answer: string | null = null;
    form.addEventListener("submit", (event) => {
      event.preventDefault();
      if (reason !== null && !reason.value.trim()) {
        error.textContent = "Give a reason first";
        reason.focus();
        return;
      }
      answer = reason === null ? "" : reason.value.trim();
      dialog.close();
    });
    dialog.addEventListener("close", () => resolve(answer), { once: true });
    replace(dialog, form);
    dialog.showModal();
    (reason ?? no).focus();
  });
}
