// The "Not stored" list: entries the server refused to store (from any station), each with the
// server's reason, the value typed (over two features with its lateral offset) and the
// instruction and robot position it was typed under, until the experimenter re-enters it (from
// the position it was actually thrown from) or dismisses it with a reason. Entries refused here
// whose refusal the server does not hold yet are listed too, from this device's queue. A
// re-entry into another step than the one it was typed under asks first, Cancel the default.

import { api, type RefusedEntry, type ShownInstruction } from "../api";
import { h, metres, replace } from "../dom";
import { forget, newKey, type Pending, refusedHere } from "../queue";
import { checkDistance } from "../validate";
import { checkLateral } from "./lateral";
import { accepting, errorText, intervalRange, type Page, type State, stepName, version } from "./session-page";

function value(distance: number | null): string {
  return distance === null ? "invalid throw" : metres(distance, 3);
}

/** The value typed: the distance and, over two features, the lateral offset. */
function typedValue(entry: { landing_distance_m: number | null; lateral_offset_m?: number | null }): string {
  const lateral = entry.lateral_offset_m;
  return lateral === null || lateral === undefined
    ? value(entry.landing_distance_m)
    : `${value(entry.landing_distance_m)}, ${metres(lateral, 3)} lateral`;
}

/** Where the robot stood: x, and y over two features. */
function robotAt(x: number | null | undefined, y: number | null | undefined): string {
  return y === null || y === undefined ? metres(x) : `x ${metres(x)}, y ${metres(y)}`;
}

/** One line for an instruction: the step, the demonstration, the aim. */
export function shown(instruction: ShownInstruction, edges: readonly number[]): string {
  const parts: string[] = [];
  if (instruction.state === "familiarisation") parts.push(`practice · ${instruction.task ?? ""}`);
  else if (instruction.state === "block") parts.push(`${instruction.condition ?? ""} · ${instruction.task ?? ""}`);
  else parts.push(instruction.state);
  const k = instruction.demonstration_number;
  if (instruction.state === "block" && k !== null && k !== undefined)
    parts.push(`demonstration ${k} of ${instruction.demonstrations_needed ?? "?"}`);
  const aim = instruction.target_interval;
  const cell = instruction.target_cell;
  if (cell !== null && cell !== undefined) parts.push(`planner asked for cell ${cell[0] + 1},${cell[1] + 1}`);
  else if (aim !== null && aim !== undefined) parts.push(`planner asked for ${intervalRange(edges, aim)}`);
  return parts.join(", ");
}

function typedUnder(page: Page, entry: RefusedEntry): string {
  return `${shown(entry.instruction, page.edges)}; robot at ${robotAt(entry.robot_base_position_m, entry.robot_base_position_y_m)}`;
}

function now(page: Page, s: State): string {
  const next = s.session.next;
  const y = page.lateral === null ? null : (next.base_position_y_m ?? s.session.robot_base_position_y_m);
  return `${shown({ ...next, state: s.session.state }, page.edges)}; robot at ${robotAt(next.base_position_m ?? s.session.robot_base_position_m, y)}`;
}

function item(page: Page, s: State, entry: RefusedEntry): HTMLElement {
  const when = new Date(entry.typed_at).toLocaleTimeString();
  return h(
    "li",
    { class: "not-stored-entry", "data-id": entry.id },
    h("strong", { class: "not-stored-value" }, typedValue(entry)),
    ` — refused (${entry.status}): `,
    h("span", { class: "not-stored-reason" }, entry.reason),
    h("br"),
    h("span", { class: "muted" }, `Typed under ${typedUnder(page, entry)}, at ${entry.station}, ${when}.`),
    h(
      "div",
      { class: "row" },
      h(
        "button",
        {
          type: "button",
          class: "small primary",
          disabled: !accepting(page),
          onclick: () => openReEntry(page, s, entry),
        },
        "Re-enter",
      ),
      h("button", { type: "button", class: "small", onclick: () => openDismissal(page, entry) }, "Dismiss"),
    ),
  );
}

function localItem(entry: Pending): HTMLElement {
  const unrecorded = entry.refusal?.unrecorded;
  return h(
    "li",
    { class: "not-stored-entry local", "data-key": entry.key },
    h("strong", { class: "not-stored-value" }, typedValue(entry)),
    ` — refused (${entry.refusal?.status ?? "?"}): `,
    h("span", { class: "not-stored-reason" }, entry.refusal?.reason ?? ""),
    h("br"),
    unrecorded === undefined
      ? h("span", { class: "muted" }, "Kept on this device until the server records the refusal.")
      : h(
          "span",
          {},
          `The server would not record the refusal either (${unrecorded}): it is kept only on this device. `,
          h(
            "button",
            {
              type: "button",
              class: "small",
              onclick: () =>
                // biome-ignore lint/suspicious/noAlert: the Forget button's prompt as it is; moving it to confirm-dialog.ts changes the page
                window.confirm("Forget this entry on this device? It was not stored.") && forget(entry.key),
            },
            "Forget",
          ),
        ),
  );
}

export function renderNotStored(page: Page, s: State): void {
  const local = refusedHere().filter(
    (p) => p.participantId === page.participantId && !s.refused.some((r) => r.key === p.key),
  );
  const section = page.el.notStored;
  section.hidden = s.refused.length === 0 && local.length === 0;
  if (section.hidden) {
    replace(section);
    return;
  }
  const count = s.refused.length + local.length;
  replace(
    section,
    h("h2", {}, `Not stored (${count})`),
    h(
      "p",
      {},
      "The server refused these entries: the throws are not in the data. Re-enter each one, or dismiss it with a reason.",
    ),
    h(
      "ul",
      { class: "not-stored-list" },
      s.refused.map((entry) => item(page, s, entry)),
      local.map(localItem),
    ),
  );
}

interface Fields {
  distance: HTMLInputElement;
  position: HTMLInputElement;
  /** Over two features: the lateral offset and the robot's sideways position. */
  lateral: HTMLInputElement | null;
  positionY: HTMLInputElement | null;
  error: HTMLParagraphElement;
}

function number(input: HTMLInputElement): number | null {
  const text = input.value.trim();
  const parsed = Number(text.replace(",", "."));
  return text === "" || !Number.isFinite(parsed) ? null : parsed;
}

/** The second measurement and the robot's y of a re-entry over two features ({} over one),
 * or the message that says what is missing. */
function secondFeature(
  page: Page,
  fields: Fields,
): { lateral_offset_m?: number; robot_base_position_y_m?: number } | { message: string; input: HTMLInputElement } {
  if (page.lateral === null || fields.lateral === null || fields.positionY === null) return {};
  const check = checkLateral(fields.lateral.value, page.lateral.limits);
  if (check.kind !== "ok")
    return { message: check.kind === "error" ? check.message : "Type the lateral offset", input: fields.lateral };
  const y = number(fields.positionY);
  if (y === null)
    return { message: "Type where the robot stood sideways for this throw, in metres", input: fields.positionY };
  return { lateral_offset_m: check.value, robot_base_position_y_m: y };
}

/** The step ``entry`` was typed under and the step it would be stored in now, when the two
 * differ (null when they do not, or when the station did not say). */
function otherStep(page: Page, entry: RefusedEntry): { typed: string; now: string } | null {
  const s = page.state;
  const typed = entry.instruction.step_index;
  const current = s?.session.current_step?.index;
  if (s === null || typed === null || typed === undefined || current === undefined || typed === current) return null;
  return { typed: stepName(s, typed), now: stepName(s, current) };
}

/**
 * Ask, in the re-entry's dialog, whether to store the throw in the step the session is in now
 * rather than the one it was typed under; Cancel has the focus, so Enter stores nothing.
 */
function confirmOtherStep(page: Page, entry: RefusedEntry, steps: { typed: string; now: string }): Promise<boolean> {
  const dialog = page.el.dialog;
  return new Promise((resolve) => {
    let answer = false;
    const no = h("button", { type: "button", id: "reenter-step-cancel", onclick: () => dialog.close() }, "Cancel");
    const yes = h(
      "button",
      {
        type: "button",
        class: "warn",
        id: "reenter-step-confirm",
        onclick: () => {
          answer = true;
          dialog.close();
        },
      },
      `Store it in ${steps.now}`,
    );
    replace(
      dialog,
      h(
        "form",
        { method: "dialog", novalidate: true },
        h("h2", { id: "dialog-title" }, `Re-enter ${typedValue(entry)} in another step?`),
        h(
          "p",
          { id: "reenter-step-text" },
          `It was typed under ${steps.typed}; the session is now in ${steps.now}. Stored now, it counts in ${steps.now}, and the data say it was re-entered from ${steps.typed}.`,
        ),
        h("div", { class: "row" }, yes, no),
      ),
    );
    dialog.addEventListener("close", () => resolve(answer), { once: true });
    no.focus();
  });
}

async function reEnter(page: Page, entry: RefusedEntry, fields: Fields): Promise<void> {
  const check = checkDistance(fields.distance.value, page.limits);
  const position = number(fields.position);
  if (check.kind !== "ok") {
    fields.error.textContent = check.kind === "error" ? check.message : "Type the landing distance";
    fields.distance.focus();
    return;
  }
  if (position === null) {
    fields.error.textContent = "Type where the robot stood for this throw, in metres";
    fields.position.focus();
    return;
  }
  const second = secondFeature(page, fields);
  if ("message" in second) {
    fields.error.textContent = second.message;
    second.input.focus();
    return;
  }
  const body = {
    landing_distance_m: check.value,
    robot_base_position_m: position,
    ...second,
    resolves_refused_entry_id: entry.id,
  };
  const steps = otherStep(page, entry);
  if (steps !== null && !(await confirmOtherStep(page, entry, steps))) {
    page.el.feedback.textContent = `Not re-entered: ${typedValue(entry)} stays under "Not stored".`;
    return;
  }
  await api
    .reEnter(page.participantId, version(page), newKey(), body)
    .then(() => {
      page.el.dialog.close();
      page.el.feedback.textContent = `Re-entered ${typedValue({ landing_distance_m: check.value, lateral_offset_m: second.lateral_offset_m })}, thrown with the robot at ${robotAt(position, second.robot_base_position_y_m)}.`;
      return page.load();
    })
    .catch((e: unknown) => {
      // After a confirmation the dialog is closed: the page's feedback says it instead.
      if (page.el.dialog.open) fields.error.textContent = errorText(e);
      else page.el.feedback.textContent = `Not re-entered: ${errorText(e)}`;
      void page.load();
    });
}

/** The re-entry's inputs of the second feature with their labels (none over one feature). */
function secondInputs(page: Page, fields: Fields): HTMLElement[] {
  if (page.lateral === null || fields.lateral === null || fields.positionY === null) return [];
  return [
    h("label", { for: "reenter-lateral" }, "Lateral offset (m, + = robot's left)"),
    fields.lateral,
    h("label", { for: "reenter-position-y" }, "Robot's sideways position it was thrown from (m)"),
    fields.positionY,
  ];
}

function openReEntry(page: Page, s: State, entry: RefusedEntry): void {
  const dialog = page.el.dialog;
  const two = page.lateral !== null;
  const fields: Fields = {
    distance: h("input", {
      id: "reenter-distance",
      inputmode: "decimal",
      autocomplete: "off",
      value: entry.landing_distance_m ?? "",
    }),
    position: h("input", {
      id: "reenter-position",
      inputmode: "decimal",
      autocomplete: "off",
      value: entry.robot_base_position_m ?? "",
    }),
    lateral: two
      ? h("input", {
          id: "reenter-lateral",
          inputmode: "decimal",
          autocomplete: "off",
          value: entry.lateral_offset_m ?? "",
        })
      : null,
    positionY: two
      ? h("input", {
          id: "reenter-position-y",
          inputmode: "decimal",
          autocomplete: "off",
          value: entry.robot_base_position_y_m ?? entry.instruction.base_position_y_m ?? "",
        })
      : null,
    error: h("p", { class: "error", role: "alert", id: "reenter-error" }),
  };
  const form = h(
    "form",
    { method: "dialog", novalidate: true },
    h("h2", { id: "dialog-title" }, `Re-enter ${typedValue(entry)} (not stored)`),
    h("p", { class: "muted" }, `Refused: ${entry.reason}`),
    h(
      "dl",
      { class: "belief" },
      h("dt", {}, "Typed under"),
      h("dd", { id: "reenter-typed-under" }, typedUnder(page, entry)),
      h("dt", {}, "Now"),
      h("dd", { id: "reenter-now" }, now(page, s)),
    ),
    h("label", { for: "reenter-distance" }, "Landing distance (m)"),
    fields.distance,
    h("label", { for: "reenter-position" }, "Robot position it was thrown from (m)"),
    fields.position,
    ...secondInputs(page, fields),
    fields.error,
    h(
      "div",
      { class: "row" },
      h("button", { type: "submit", class: "primary", id: "reenter-confirm" }, "Store this throw"),
      h("button", { type: "button", onclick: () => dialog.close() }, "Cancel"),
    ),
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    void reEnter(page, entry, fields);
  });
  replace(dialog, form);
  dialog.showModal();
  fields.distance.focus();
}

function openDismissal(page: Page, entry: RefusedEntry): void {
  const dialog = page.el.dialog;
  const reason = h("input", { id: "dismiss-reason", required: true });
  const error = h("p", { class: "error", role: "alert", id: "dismiss-error" });
  const form = h(
    "form",
    { method: "dialog", novalidate: true },
    h("h2", { id: "dialog-title" }, `Dismiss ${typedValue(entry)} (not stored)`),
    h("p", { class: "muted" }, "The throw stays out of the data; the refusal and your reason are kept."),
    h("label", { for: "dismiss-reason" }, "Reason (required)"),
    reason,
    error,
    h(
      "div",
      { class: "row" },
      h("button", { type: "submit", class: "primary", id: "dismiss-confirm" }, "Dismiss"),
      h("button", { type: "button", onclick: () => dialog.close() }, "Cancel"),
    ),
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    if (!reason.value.trim()) {
      error.textContent = "Give a reason for dismissing it";
      reason.focus();
      return;
    }
    api
      .dismissRefusal(page.participantId, entry.id, reason.value.trim())
      .then(() => {
        dialog.close();
        page.el.feedback.textContent = `Dismissed ${typedValue(entry)}: not stored.`;
        return page.load();
      })
      .catch((e: unknown) => {
        error.textContent = errorText(e);
        void page.load();
      });
  });
  replace(dialog, form);
  dialog.showModal();
  reason.focus();
}
