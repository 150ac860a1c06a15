// The dashboard's two forms: a study from a protocol, and a participant's enrolment (with
// optional demographics and an override of the counterbalanced orders).

import {
  ApiError,
  api,
  type DemographicsIn,
  type Participant,
  type ParticipantIn,
  type PlannerSpec,
  type Protocol,
  type Study,
  type Target,
} from "../api";
import { h } from "../dom";

/** An API error with the fields it names. */
export function errorText(error: unknown): string {
  if (error instanceof ApiError) {
    const fields = error.errors.map((e) => `${e.field}: ${e.message}`).join("; ");
    return fields ? `${error.message} — ${fields}` : error.message;
  }
  return String(error);
}

const PAPER_ITEMS = [
  {
    id: "landing_distance_diversity",
    text: "How important is the diversity of landing distances in the demonstrations for the robot to master ball-throwing?",
  },
  {
    id: "arm_average_velocity",
    text: "How important is the robot arm's average velocity in the demonstrations for the robot to master ball-throwing?",
  },
  {
    id: "hand_final_position",
    text: "How important is the robot hand's final stopping position in the demonstrations for the robot to master ball-throwing?",
  },
];

interface FieldSpec {
  name: string;
  label: string;
  value: string;
  type?: "number" | "text";
  step?: string;
}

const FORM_FIELDS: FieldSpec[] = [
  { name: "name", label: "Study name", value: "Ball-throwing study", type: "text" },
  { name: "demonstrations_per_block", label: "Demonstrations per block", value: "12", step: "1" },
  { name: "low", label: "Valid range from (m)", value: "0.3", step: "0.01" },
  { name: "high", label: "Valid range to (m)", value: "1.5", step: "0.01" },
  { name: "interval", label: "Interval length (m)", value: "0.2", step: "0.01" },
  { name: "plausible_max", label: "Largest plausible distance (m)", value: "10", step: "0.1" },
  { name: "sigma_d", label: "sigma_d (teacher spread, intervals)", value: "0.5", step: "0.05" },
  {
    name: "target_area_distance",
    label: "Target area distance from the natural position (m)",
    value: "0.9",
    step: "0.01",
  },
  { name: "travel_min", label: "Base travel limit, back (m)", value: "-0.5", step: "0.01" },
  { name: "travel_max", label: "Base travel limit, forward (m)", value: "0.5", step: "0.01" },
  { name: "consecutive_valid", label: "Familiarisation: consecutive valid throws", value: "3", step: "1" },
  { name: "time_limit_s", label: "Familiarisation: time limit (s)", value: "300", step: "1" },
];

const PLANNERS: [PlannerSpec["kind"], string][] = [
  ["exact", "exact (the paper's teacher model)"],
  ["adaptive", "adaptive (learns this teacher)"],
];
const TARGET_KINDS: Target["kind"][] = ["uniform", "normal", "bimodal"];

/** The protocol the form's inputs describe (the selects offer only the values they are cast to). */
function formProtocol(
  inputs: Map<string, HTMLInputElement>,
  planner: HTMLSelectElement,
  target: HTMLSelectElement,
): Protocol {
  const num = (name: string): number => Number(inputs.get(name)?.value);
  const on = (name: string): boolean => inputs.get(name)?.checked ?? false;
  const tasks = [
    on("forward") && { id: "forward", label: "Forward ball-throwing", direction: 1 as const },
    on("backward") && { id: "backward", label: "Backward ball-throwing", direction: -1 as const },
  ].filter((t) => t !== false);
  return {
    name: inputs.get("name")?.value ?? "",
    tasks,
    conditions: (["natural", "active"] as const).filter(on),
    demonstrations_per_block: num("demonstrations_per_block"),
    feature: {
      name: "landing_distance",
      unit: "m",
      low: num("low"),
      high: num("high"),
      interval: num("interval"),
      plausible_max: num("plausible_max"),
    },
    target: { kind: target.value as Target["kind"], counts: null },
    sigma_d: num("sigma_d"),
    planner: { kind: planner.value as PlannerSpec["kind"], objective: "deviation", model_path: null, checksum: null },
    geometry: {
      natural_base_x: 0,
      target_area_distance: num("target_area_distance"),
      travel_min: num("travel_min"),
      travel_max: num("travel_max"),
    },
    familiarisation: { consecutive_valid: num("consecutive_valid"), time_limit_s: num("time_limit_s") },
    questionnaire: on("questionnaire")
      ? {
          items: PAPER_ITEMS,
          scale_min: 1,
          scale_max: 5,
          low_label: "not important at all",
          high_label: "extremely important",
          after_condition: 1,
        }
      : null,
  };
}

export function protocolForm(onCreated: (study: Study) => void): HTMLElement {
  const error = h("p", { class: "error", role: "alert" });
  const inputs = new Map<string, HTMLInputElement>();
  const fields = FORM_FIELDS.map((spec) => {
    const input = h("input", {
      id: `pf-${spec.name}`,
      name: spec.name,
      type: spec.type ?? "number",
      step: spec.step,
      value: spec.value,
      required: true,
    });
    inputs.set(spec.name, input);
    return h("div", { class: "field" }, h("label", { for: input.id }, spec.label), input);
  });
  const check = (name: string, label: string, checked = true): HTMLInputElement => {
    const input = h("input", { type: "checkbox", id: `pf-${name}`, checked });
    inputs.set(name, input);
    return h("label", { class: "check" }, input, ` ${label}`) as unknown as HTMLInputElement;
  };
  const planner = h(
    "select",
    { id: "pf-planner" },
    PLANNERS.map(([kind, text]) => h("option", { value: kind }, text)),
  );
  const target = h("select", { id: "pf-target" }, ...TARGET_KINDS.map((k) => h("option", { value: k }, k)));
  const form = h(
    "form",
    { class: "protocol-form", "aria-label": "Protocol" },
    h(
      "fieldset",
      {},
      h("legend", {}, "Tasks and conditions"),
      check("forward", "Forward ball-throwing"),
      check("backward", "Backward ball-throwing"),
      check("natural", "Natural condition"),
      check("active", "Active condition"),
      check("questionnaire", "Questionnaire after the first condition (the paper's three items)"),
    ),
    h(
      "div",
      { class: "grid" },
      ...fields,
      h("div", { class: "field" }, h("label", { for: "pf-planner" }, "Planner"), planner),
      h("div", { class: "field" }, h("label", { for: "pf-target" }, "Target distribution"), target),
    ),
    error,
    h("button", { type: "submit", class: "primary" }, "Create study from this protocol"),
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const protocol = formProtocol(inputs, planner, target);
    error.textContent = "Creating (solving the planner)…";
    api
      .createStudy({ protocol })
      .then(onCreated)
      .catch((e: unknown) => {
        error.textContent = errorText(e);
      });
  });
  return form;
}

export function orderText(items: string[]): string {
  return items.join(" → ");
}

interface OrderPicker<T extends string> {
  element: HTMLElement;
  /** The chosen order, or null when nothing is chosen (counterbalanced). */
  order: () => T[] | null;
  /** Why the choice is not a complete order (every item once), or null when it is one. */
  problem: () => string | null;
}

/** One select per position, each offering the items: an order is every item exactly once. */
function orderPicker<T extends string>(id: string, label: string, items: T[]): OrderPicker<T> {
  const selects = items.map((_, i) =>
    h(
      "select",
      { id: `${id}-${i + 1}`, "aria-label": `${label}, position ${i + 1}` },
      h("option", { value: "" }, "(counterbalanced)"),
      items.map((item) => h("option", { value: item }, item)),
    ),
  );
  // Each select offers the items only (or nothing): its value is one of them or "".
  const chosen = (): T[] => selects.map((s) => s.value as T);
  return {
    element: h(
      "fieldset",
      { class: "field", id },
      h("legend", {}, label),
      ...selects.map((s, i) => h("label", {}, `${i + 1}. `, s)),
    ),
    order: () => (chosen().every((v) => v === "") ? null : chosen()),
    problem: () => {
      const values = chosen();
      if (values.some((v) => v === ""))
        return `${label}: choose every position (or none, for the counterbalanced order)`;
      if (new Set(values).size !== values.length) return `${label}: each of ${orderText(items)} exactly once`;
      return null;
    },
  };
}

const DEMOGRAPHICS: [string, keyof DemographicsIn][] = [
  ["demo-age", "age_bracket"],
  ["demo-gender", "gender"],
  ["demo-coding", "coding_experience"],
  ["demo-throwing", "ball_throwing_experience"],
];

/** The demographics chosen in the enrolment form (a select left at "(not given)" is left out). */
function givenDemographics(): DemographicsIn {
  const demographics: DemographicsIn = {};
  for (const [id, key] of DEMOGRAPHICS) {
    const value = (document.getElementById(id) as HTMLSelectElement).value.trim();
    if (value) demographics[key] = value;
  }
  return demographics;
}

export function enrolForm(study: Study, onEnrolled: (p: Participant) => void): HTMLElement {
  const error = h("p", { class: "error", role: "alert" });
  const select = (id: string, label: string, options: string[]): HTMLElement =>
    h(
      "div",
      { class: "field" },
      h("label", { for: id }, label),
      h(
        "select",
        { id },
        h("option", { value: "" }, "(not given)"),
        options.map((o) => h("option", { value: o }, o)),
      ),
    );
  const conditions = orderPicker("override-conditions", "Condition order", study.protocol.conditions);
  const tasks = orderPicker(
    "override-tasks",
    "Task order",
    study.protocol.tasks.map((t) => t.id),
  );
  const reason = h("input", { id: "override-reason" });
  const form = h(
    "form",
    { class: "enrol-form", "aria-label": "Enrol a participant" },
    h(
      "details",
      {},
      h("summary", {}, "Optional demographics (kept apart from the session data)"),
      h(
        "div",
        { class: "grid" },
        select("demo-age", "Age bracket", ["18-24", "25-34", "35-44", "45-54", "55-64", "65+"]),
        select("demo-gender", "Gender", ["female", "male", "non-binary", "prefer not to say"]),
        select("demo-coding", "Coding experience", ["none", "some", "a lot"]),
        select("demo-throwing", "Ball-throwing experience", ["none", "some", "a lot"]),
      ),
    ),
    h(
      "details",
      {},
      h("summary", {}, "Override the counterbalanced orders (needs a reason)"),
      h(
        "div",
        { class: "grid" },
        conditions.element,
        tasks.element,
        h("div", { class: "field" }, h("label", { for: reason.id }, "Reason (required for an override)"), reason),
      ),
    ),
    error,
    h("button", { type: "submit", class: "primary", id: "enrol" }, "Enrol a participant"),
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const demographics = givenDemographics();
    const given = Object.keys(demographics).length > 0 ? { demographics } : {};
    let body: ParticipantIn = given;
    const conditionOrder = conditions.order();
    const taskOrder = tasks.order();
    if (conditionOrder !== null || taskOrder !== null) {
      const problem =
        [conditions.problem(), tasks.problem()].find((p) => p !== null) ??
        (reason.value.trim() ? null : "Give the reason for the override");
      if (problem !== null || conditionOrder === null || taskOrder === null) {
        error.textContent = problem;
        return;
      }
      body = { ...given, condition_order: conditionOrder, task_order: taskOrder, override_reason: reason.value.trim() };
    }
    error.textContent = "";
    api
      .enrol(study.id, body)
      .then(onEnrolled)
      .catch((e: unknown) => {
        error.textContent = errorText(e);
      });
  });
  return form;
}
