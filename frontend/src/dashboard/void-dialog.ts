// The dialog that voids an entry, with a reason and optionally a re-entered distance (over two
// features with its lateral offset): nothing is overwritten, the entry is kept and marked void.

import { api, type Demonstration, type ReEntry } from "../api";
import { h, metres, replace } from "../dom";
import { checkDistance } from "../validate";
import { checkLateral } from "./lateral";
import { errorText, type Page, version } from "./session-page";

interface VoidFields {
  reason: HTMLInputElement;
  again: HTMLInputElement;
  /** Over two features: the re-entered lateral offset. */
  lateral: HTMLInputElement | null;
  error: HTMLParagraphElement;
}

/** The re-entry the fields give (undefined to void only), or why they give none. */
function reEntry(page: Page, fields: VoidFields): ReEntry | undefined | { message: string; input: HTMLInputElement } {
  const { again, lateral } = fields;
  if (!again.value.trim()) return undefined;
  const check = checkDistance(again.value, page.limits);
  if (check.kind !== "ok") return { message: check.kind === "error" ? check.message : "", input: again };
  if (page.lateral === null || lateral === null) return { landing_distance_m: check.value };
  const side = checkLateral(lateral.value, page.lateral.limits);
  if (side.kind === "empty") return { message: "Re-enter the lateral offset too", input: lateral };
  if (side.kind !== "ok") return { message: side.message, input: lateral };
  return { landing_distance_m: check.value, lateral_offset_m: side.value };
}

function reEntered(entry: ReEntry): string {
  const lateral = entry.lateral_offset_m;
  const distance = entry.landing_distance_m ?? null;
  return `${distance === null ? "an invalid throw" : metres(distance, 3)}${lateral === null || lateral === undefined ? "" : `, ${metres(lateral, 3)} lateral`}`;
}

/** Send the correction the dialog's fields describe, or say why they do not describe one. */
function submitCorrection(page: Page, d: Demonstration, fields: VoidFields): void {
  const { reason, error } = fields;
  if (!reason.value.trim()) {
    error.textContent = "Give a reason for the correction";
    reason.focus();
    return;
  }
  const reEnter = reEntry(page, fields);
  if (reEnter !== undefined && "message" in reEnter) {
    error.textContent = reEnter.message;
    reEnter.input.focus();
    return;
  }
  api
    .correct(page.participantId, version(page), d.id, reason.value.trim(), reEnter)
    // The dialog closes once the page holds the session's new version: a throw typed right
    // after it is sent against that version, not refused as coming from a stale page.
    .then(() => page.load())
    .then(() => {
      page.el.dialog.close();
      page.el.feedback.textContent = `Entry #${d.id} voided${reEnter === undefined ? "" : ` and re-entered as ${reEntered(reEnter)}`}.`;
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
    lateral:
      page.lateral === null
        ? null
        : h("input", { id: "void-reenter-lateral", inputmode: "decimal", autocomplete: "off" }),
    error: h("p", { class: "error", role: "alert", id: "void-error" }),
  };
  const reform = h(
    "form",
    { method: "dialog", novalidate: true },
    h(
      "h2",
      { id: "dialog-title" },
      `Void entry #${d.id} (${d.landing_distance_m === null ? "invalid throw" : metres(d.landing_distance_m, 3)})`,
    ),
    h(
      "p",
      { id: "void-help", class: "muted" },
      "Nothing is overwritten: the entry is kept, marked void, with your reason.",
    ),
    h("label", { for: "void-reason" }, "Reason (required)"),
    fields.reason,
    h("label", { for: "void-reenter" }, "Re-enter the distance (m) — leave empty to void only"),
    fields.again,
    ...(fields.lateral === null
      ? []
      : [
          h("label", { for: "void-reenter-lateral" }, "Re-enter the lateral offset (m, + = robot's left)"),
          fields.lateral,
        ]),
    fields.error,
    h(
      "div",
      { class: "row" },
      h("button", { type: "submit", class: "primary", id: "void-confirm" }, "Void"),
      h("button", { type: "button", id: "void-cancel", onclick: () => dialog.close() }, "Cancel"),
    ),
  );
  reform.addEventListener("submit", (event) => {
    event.preventDefault();
    submitCorrection(page, d, fields);
  });
  replace(dialog, reform);
  dialog.showModal();
  fields.reason.focus();
}
