// The participant's questionnaire: items in their stored order, every item required, one submission.

import "../style.css";
import { ApiError, api, type QuestionnaireView } from "../api";
import { h, replace } from "../dom";

const root = document.getElementById("app") as HTMLElement;
const token = decodeURIComponent(location.pathname.replace(/\/+$/, "").split("/").pop() ?? "");

function thanks(): void {
  document.title = "Thank you";
  const heading = h("h1", { tabindex: -1, id: "thanks" }, "Thank you!");
  replace(
    root,
    h(
      "div",
      { class: "card" },
      heading,
      h("p", {}, "Your answers have been saved. Please hand the device back to the experimenter."),
    ),
  );
  heading.focus();
}

function message(title: string, text: string, retry = false): void {
  replace(
    root,
    h(
      "div",
      { class: "card" },
      h("h1", {}, title),
      h("p", {}, text),
      retry ? h("button", { type: "button", class: "primary", onclick: () => void start() }, "Try again") : null,
    ),
  );
}

function form(q: QuestionnaireView): void {
  const points = Array.from({ length: q.scale_max - q.scale_min + 1 }, (_, i) => q.scale_min + i);
  const error = h("div", { class: "error", role: "alert", id: "form-error" });
  const submit = h("button", { type: "submit", class: "primary big", id: "submit" }, "Submit answers");
  const pointLabel = (p: number): string => (p === q.scale_min ? q.low_label : p === q.scale_max ? q.high_label : "");
  const items = q.items.map((item, index) =>
    h(
      "fieldset",
      { class: "likert", id: `item-${item.id}`, "aria-describedby": "scale-help" },
      h("legend", {}, h("span", { class: "item-number" }, `${index + 1}. `), item.text),
      h(
        "div",
        { class: "scale" },
        points.map((p) => {
          const id = `answer-${item.id}-${p}`;
          const label = pointLabel(p);
          return h(
            "label",
            { class: "point", for: id },
            h("input", { type: "radio", id, name: item.id, value: p, required: true }),
            h("span", { class: "point-number" }, p),
            label ? h("span", { class: "point-label" }, label) : null,
          );
        }),
      ),
    ),
  );
  const element = h(
    "form",
    { class: "card questionnaire", "aria-labelledby": "q-title", novalidate: true },
    h("h1", { id: "q-title" }, "Questionnaire"),
    h(
      "p",
      { id: "scale-help" },
      `Answer every question on a scale from ${q.scale_min} (${q.low_label}) to ${q.scale_max} (${q.high_label}).`,
    ),
    items,
    error,
    submit,
  );
  element.addEventListener("submit", (event) => {
    event.preventDefault();
    const answers: Record<string, number> = {};
    const missing: number[] = [];
    q.items.forEach((item, i) => {
      const checked = element.querySelector<HTMLInputElement>(`input[name="${CSS.escape(item.id)}"]:checked`);
      if (checked) answers[item.id] = Number(checked.value);
      else missing.push(i);
      document.getElementById(`item-${item.id}`)?.classList.toggle("missing", !checked);
    });
    if (missing.length > 0) {
      error.textContent = `Please answer every question (missing: ${missing.map((i) => i + 1).join(", ")}).`;
      const first = q.items[missing[0] ?? 0];
      if (first) element.querySelector<HTMLInputElement>(`input[name="${CSS.escape(first.id)}"]`)?.focus();
      return;
    }
    submit.disabled = true;
    error.textContent = "";
    api
      .answer(token, answers)
      .then(thanks)
      .catch((e: unknown) => {
        submit.disabled = false;
        if (e instanceof ApiError && e.status === 409) {
          void start();
          return;
        }
        error.textContent =
          e instanceof ApiError && e.network
            ? "No connection: your answers are still here, please try again."
            : `Could not submit: ${(e as Error).message}`;
      });
  });
  replace(root, element);
}

async function start(): Promise<void> {
  try {
    const q = await api.questionnaire(token);
    if (q.submitted) thanks();
    else if (q.open) form(q);
    else
      message(
        "Not open yet",
        "The questionnaire opens when the experimenter reaches this step. Please wait and reload this page.",
        true,
      );
  } catch (e) {
    if (e instanceof ApiError && (e.status === 404 || e.status === 422))
      message("Link not valid", "This questionnaire link is not valid. Please ask the experimenter.");
    else message("No connection", "The questionnaire could not be loaded.", true);
  }
}

void start();
