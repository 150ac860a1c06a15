// The dialog that voids an entry, with a reason and optionally a re-entered distance: nothing
// is overwritten, the entry is kept and marked void.

import { api, type Demonstration } from "../api";
import { h, metres, replace } from "../dom";
import { checkDistance } from "../validate";
import { errorText, version, type Page } from "./session-page";

interface VoidFields {
  reason: HTMLInputElement;
  again: HTMLInputElement;
  error: HTMLParagraphElement;
}

/** Send the correction the dialog's fields describe, or say why they do not describe one. */
function submitCorrection(page: Page, d: Demonstration, fields: VoidFields): void {
  const { reason, again, error } = fields;
  if (!reason.value.trim()) {
    error.textContent = "Give a reason for the correction";
    reason.focus();
    return;
  }
  let reEnter: number | undefined;
  if (again.value.trim()) {
    const check = checkDistance(again.value, page.limits);
    if (check.kind !== "ok") {
      error.textContent = check.kind === "error" ? check.message : "";
      again.focus();
      return;
    }
    reEnter = check.value;
  }
  api
    .correct(page.participantId, version(page), d.id, reason.value.trim(), reEnter)
    // The dialog closes once the page holds the session's new version: a throw typed right
    // after it is sent against that version, not refused as coming from a stale page.
    .then(() => page.load())
    .then(() => {
      page.el.dialog.close();
      page.el.feedback.textContent = `Entry #${d.id} voided${reEnter === undefined ? "" : ` and re-entered as ${metres(reEnter, 3)}`}.`;
    })
    .catch((e: unknown) => {
      error.textContent = errorText(e);
      void page.load();
    });
}

export function openVoid(page: Page, d: Demonstration): void {
  const dialog = page.el.dialog;
  const fields: VoidFields = {
    reason: h("input", { id: "void-reason", required: true, "aria-describedby": "void-help" }),
    again: h("input", { id: "void-reenter", inputmode: "decimal", autocomplete: "off" }),
    error: h("p", { class: "error", role: "alert", id: "void-error" }),
  };
  const reform = h(
    "form",
    { method: "dialog", novalidate: true },
    h("h2", { id: "dialog-title" }, `Void entry #${d.id} (${d.landing_distance_m === null ? "invalid throw" : metres(d.landing_distance_m, 3)})`),
    h("p", { id: "void-help", class: "muted" }, "Nothing is overwritten: the entry is kept, marked void, with your reason."),
    h("label", { for: "void-reason" }, "Reason (required)"),
    fields.reason,
    h("label", { for: "void-reenter" }, "Re-enter the distance (m) — leave empty to void only"),
    fields.again,
    fields.error,
    h("div", { class: "row" }, h("button", { type: "submit", class: "primary", id: "void-confirm" }, "Void"), h("button", { type: "button", id: "void-cancel", onclick: () => dialog.close() }, "Cancel")),
  );
  reform.addEventListener("submit", (event) => {
    event.preventDefault();
    submitCorrection(page, d, fields);
  });
  replace(dialog, reform);
  dialog.showModal();
  fields.reason.focus();
}
