// Studies: list, create (preset or protocol form), overview with enrolment, progress, e_dev, exports.

import { ApiError, api, raw, type ComparedGroups, type Comparison, type ExportJson, type Participant, type Protocol, type Study, type StudyAnalysis, type Summary } from "../api";
import { h, replace } from "../dom";

function errorText(error: unknown): string {
  if (error instanceof ApiError) {
    const fields = error.errors.map((e) => `${e.field}: ${e.message}`).join("; ");
    return fields ? `${error.message} — ${fields}` : error.message;
  }
  return String(error);
}

const PAPER_ITEMS = [
  { id: "landing_distance_diversity", text: "How important is the diversity of landing distances in the demonstrations for the robot to master ball-throwing?" },
  { id: "arm_average_velocity", text: "How important is the robot arm's average velocity in the demonstrations for the robot to master ball-throwing?" },
  { id: "hand_final_position", text: "How important is the robot hand's final stopping position in the demonstrations for the robot to master ball-throwing?" },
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
  { name: "target_area_distance", label: "Target area distance from the natural position (m)", value: "0.9", step: "0.01" },
  { name: "travel_min", label: "Base travel limit, back (m)", value: "-0.5", step: "0.01" },
  { name: "travel_max", label: "Base travel limit, forward (m)", value: "0.5", step: "0.01" },
  { name: "consecutive_valid", label: "Familiarisation: consecutive valid throws", value: "3", step: "1" },
  { name: "time_limit_s", label: "Familiarisation: time limit (s)", value: "300", step: "1" },
];

function protocolForm(onCreated: (study: Study) => void): HTMLElement {
  const error = h("p", { class: "error", role: "alert" });
  const inputs = new Map<string, HTMLInputElement>();
  const fields = FORM_FIELDS.map((spec) => {
    const input = h("input", { id: `pf-${spec.name}`, name: spec.name, type: spec.type ?? "number", step: spec.step, value: spec.value, required: true });
    inputs.set(spec.name, input);
    return h("div", { class: "field" }, h("label", { for: input.id }, spec.label), input);
  });
  const check = (name: string, label: string, checked = true): HTMLInputElement => {
    const input = h("input", { type: "checkbox", id: `pf-${name}`, checked });
    inputs.set(name, input);
    return h("label", { class: "check" }, input, ` ${label}`) as unknown as HTMLInputElement;
  };
  const planner = h("select", { id: "pf-planner" }, h("option", { value: "exact" }, "exact (the paper's teacher model)"), h("option", { value: "adaptive" }, "adaptive (learns this teacher)"));
  const target = h("select", { id: "pf-target" }, ...["uniform", "normal", "bimodal"].map((k) => h("option", { value: k }, k)));
  const form = h(
    "form",
    { class: "protocol-form", "aria-label": "Protocol" },
    h("fieldset", {}, h("legend", {}, "Tasks and conditions"), check("forward", "Forward ball-throwing"), check("backward", "Backward ball-throwing"), check("natural", "Natural condition"), check("active", "Active condition"), check("questionnaire", "Questionnaire after the first condition (the paper's three items)")),
    h("div", { class: "grid" }, ...fields, h("div", { class: "field" }, h("label", { for: "pf-planner" }, "Planner"), planner), h("div", { class: "field" }, h("label", { for: "pf-target" }, "Target distribution"), target)),
    error,
    h("button", { type: "submit", class: "primary" }, "Create study from this protocol"),
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const num = (name: string): number => Number(inputs.get(name)?.value);
    const on = (name: string): boolean => inputs.get(name)?.checked ?? false;
    const tasks = [
      on("forward") && { id: "forward", label: "Forward ball-throwing", direction: 1 as const },
      on("backward") && { id: "backward", label: "Backward ball-throwing", direction: -1 as const },
    ].filter((t) => t !== false);
    const conditions = ["natural", "active"].filter(on);
    const protocol: Protocol = {
      name: inputs.get("name")?.value ?? "",
      tasks,
      conditions,
      demonstrations_per_block: num("demonstrations_per_block"),
      feature: { name: "landing_distance", unit: "m", low: num("low"), high: num("high"), interval: num("interval"), plausible_max: num("plausible_max") },
      target: { kind: target.value, counts: null },
      sigma_d: num("sigma_d"),
      planner: { kind: planner.value, objective: "deviation", model_path: null, checksum: null },
      geometry: { natural_base_x: 0, target_area_distance: num("target_area_distance"), travel_min: num("travel_min"), travel_max: num("travel_max") },
      familiarisation: { consecutive_valid: num("consecutive_valid"), time_limit_s: num("time_limit_s") },
      questionnaire: on("questionnaire")
        ? { items: PAPER_ITEMS, scale_min: 1, scale_max: 5, low_label: "not important at all", high_label: "extremely important", after_condition: 1 }
        : null,
    };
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

export async function renderStudies(view: HTMLElement): Promise<() => void> {
  const studies = await api.studies();
  const status = h("p", { role: "status", "aria-live": "polite", class: "muted" });
  const open = (study: Study): void => {
    location.hash = `#/studies/${study.id}`;
  };
  const preset = h("button", { type: "button", class: "primary", id: "create-preset" }, "Create from the paper-ballthrow preset");
  preset.addEventListener("click", () => {
    status.textContent = "Creating (solving the planner)…";
    preset.disabled = true;
    api
      .createStudy({ preset: "paper-ballthrow" })
      .then(open)
      .catch((e: unknown) => {
        status.textContent = errorText(e);
        preset.disabled = false;
      });
  });
  const adaptive = h("button", { type: "button", id: "create-adaptive" }, "…or its variant with the adaptive planner");
  adaptive.addEventListener("click", () => {
    status.textContent = "Creating…";
    api
      .createStudy({ preset: "paper-ballthrow-adaptive" })
      .then(open)
      .catch((e: unknown) => {
        status.textContent = errorText(e);
      });
  });
  replace(
    view,
    h("h1", {}, "Studies"),
    h(
      "section",
      { class: "card", "aria-labelledby": "studies-title" },
      h("h2", { id: "studies-title" }, "All studies"),
      studies.length === 0
        ? h("p", { class: "muted" }, "No study yet.")
        : h(
            "table",
            { class: "table" },
            h("thead", {}, h("tr", {}, h("th", {}, "#"), h("th", {}, "Name"), h("th", {}, "Planner"), h("th", {}, "Created"), h("th", {}, "Enrolment"))),
            h(
              "tbody",
              {},
              studies.map((s) =>
                h(
                  "tr",
                  {},
                  h("td", {}, s.id),
                  h("td", {}, h("a", { href: `#/studies/${s.id}` }, s.name)),
                  h("td", {}, s.protocol.planner.kind),
                  h("td", {}, new Date(s.created_at).toLocaleString()),
                  h("td", {}, s.frozen ? "participants enrolled (protocol frozen)" : "no participant yet"),
                ),
              ),
            ),
          ),
    ),
    h("section", { class: "card", "aria-labelledby": "create-title" }, h("h2", { id: "create-title" }, "New study"), h("div", { class: "row" }, preset, adaptive), status, h("details", {}, h("summary", {}, "…or create from a protocol form"), protocolForm(open))),
  );
  return () => undefined;
}

function download(studyId: number, format: "csv" | "json" | "paper", status: HTMLElement): void {
  status.textContent = `Preparing the ${format} export…`;
  raw(`/api/studies/${studyId}/export?format=${format}`, { headers: { Accept: "*/*" } })
    .then(async (response) => {
      const disposition = response.headers.get("Content-Disposition") ?? "";
      const name = /filename="([^"]+)"/.exec(disposition)?.[1] ?? `study-${studyId}.${format}`;
      const url = URL.createObjectURL(await response.blob());
      const link = h("a", { href: url, download: name });
      document.body.append(link);
      link.click();
      link.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10_000);
      status.textContent = `Downloaded ${name}`;
    })
    .catch((e: unknown) => {
      status.textContent = `Export failed: ${errorText(e)}`;
    });
}

function orderText(items: string[]): string {
  return items.join(" → ");
}

interface OrderPicker {
  element: HTMLElement;
  /** The chosen order, or null when nothing is chosen (counterbalanced). */
  order: () => string[] | null;
  /** Why the choice is not a complete order (every item once), or null when it is one. */
  problem: () => string | null;
}

/** One select per position, each offering the items: an order is every item exactly once. */
function orderPicker(id: string, label: string, items: string[]): OrderPicker {
  const selects = items.map((_, i) =>
    h("select", { id: `${id}-${i + 1}`, "aria-label": `${label}, position ${i + 1}` }, h("option", { value: "" }, "(counterbalanced)"), items.map((item) => h("option", { value: item }, item))),
  );
  const chosen = (): string[] => selects.map((s) => s.value);
  return {
    element: h("fieldset", { class: "field", id }, h("legend", {}, label), ...selects.map((s, i) => h("label", {}, `${i + 1}. `, s))),
    order: () => (chosen().every((v) => v === "") ? null : chosen()),
    problem: () => {
      const values = chosen();
      if (values.some((v) => v === "")) return `${label}: choose every position (or none, for the counterbalanced order)`;
      if (new Set(values).size !== values.length) return `${label}: each of ${orderText(items)} exactly once`;
      return null;
    },
  };
}

function enrolForm(study: Study, onEnrolled: (p: Participant) => void): HTMLElement {
  const error = h("p", { class: "error", role: "alert" });
  const select = (id: string, label: string, options: string[]): HTMLElement =>
    h("div", { class: "field" }, h("label", { for: id }, label), h("select", { id }, h("option", { value: "" }, "(not given)"), options.map((o) => h("option", { value: o }, o))));
  const conditions = orderPicker("override-conditions", "Condition order", study.protocol.conditions);
  const tasks = orderPicker("override-tasks", "Task order", study.protocol.tasks.map((t) => t.id));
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
      h("div", { class: "grid" }, conditions.element, tasks.element, h("div", { class: "field" }, h("label", { for: reason.id }, "Reason (required for an override)"), reason)),
    ),
    error,
    h("button", { type: "submit", class: "primary", id: "enrol" }, "Enrol a participant"),
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const value = (id: string): string => (document.getElementById(id) as HTMLInputElement | HTMLSelectElement).value.trim();
    const body: Record<string, unknown> = {};
    const demographics: Record<string, string> = {};
    for (const [id, key] of [["demo-age", "age_bracket"], ["demo-gender", "gender"], ["demo-coding", "coding_experience"], ["demo-throwing", "ball_throwing_experience"]] as const) {
      if (value(id)) demographics[key] = value(id);
    }
    if (Object.keys(demographics).length > 0) body.demographics = demographics;
    const conditionOrder = conditions.order();
    const taskOrder = tasks.order();
    if (conditionOrder !== null || taskOrder !== null) {
      const problem = [conditions.problem(), tasks.problem()].find((p) => p !== null) ?? (reason.value.trim() ? null : "Give the reason for the override");
      if (problem !== null) {
        error.textContent = problem;
        return;
      }
      body.condition_order = conditionOrder;
      body.task_order = taskOrder;
      body.override_reason = reason.value.trim();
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

function fmt(value: number | null | undefined, digits = 3): string {
  return value === null || value === undefined ? "—" : value.toFixed(digits);
}

const NOT_YET = "not enough data yet";

function meanSd(summary: Summary | undefined): string {
  return summary === undefined ? "—" : `${fmt(summary.mean)} (${fmt(summary.sd)})`;
}

function tText(c: Comparison | null): string {
  if (c === null || c.t === null || c.df === null) return "—";
  return `t(${Number.isInteger(c.df) ? c.df : c.df.toFixed(1)}) = ${c.t.toFixed(2)}`;
}

function pText(c: Comparison | null): string {
  if (c === null || c.p === null) return "—";
  return c.p < 0.001 ? "< 0.001" : c.p.toFixed(3);
}

/** Natural M (SD), active M (SD), t(df), p, d, n: the cells of one row of a comparison table. */
function comparisonCells(groups: ComparedGroups | null, n: number): HTMLElement[] {
  const c = groups?.comparison ?? null;
  return [
    h("td", { class: "num" }, meanSd(groups?.summaries.natural)),
    h("td", { class: "num" }, meanSd(groups?.summaries.active)),
    h("td", { class: "num" }, tText(c)),
    h("td", { class: "num" }, pText(c)),
    h("td", { class: "num" }, fmt(c?.cohens_d, 2)),
    h("td", { class: "num" }, n),
  ];
}

function comparisonTable(id: string, first: string, groups: [string, string], rows: HTMLElement[]): HTMLElement {
  return h(
    "div",
    { class: "scroll" },
    h(
      "table",
      { class: "table", id },
      h("thead", {}, h("tr", {}, h("th", {}, first), h("th", {}, `${groups[0]} M (SD)`), h("th", {}, `${groups[1]} M (SD)`), h("th", {}, "t(df)"), h("th", {}, "p"), h("th", {}, "d"), h("th", {}, "n"))),
      h("tbody", {}, rows),
    ),
  );
}

function analysisSection(study: Study, analysis: StudyAnalysis): HTMLElement {
  const taskRows = study.protocol.tasks.map((task) => {
    const deviation = analysis.tasks[task.id]?.deviation ?? null;
    const n = deviation?.paired_participants.length ?? 0;
    return h("tr", { "data-task": task.id }, h("td", {}, task.label), comparisonCells(deviation, n));
  });
  const pending = study.protocol.tasks.some((t) => (analysis.tasks[t.id]?.deviation?.comparison ?? null) === null);
  const items = new Map((study.protocol.questionnaire?.items ?? []).map((i) => [i.id, i.text]));
  const itemRows = analysis.questionnaire.map((item) => {
    const n = Object.values(item.summaries).reduce((sum, s) => sum + s.n, 0);
    return h("tr", { "data-item": item.item }, h("td", { title: items.get(item.item) ?? null }, item.item), comparisonCells(item, n));
  });
  const bcRows = Object.entries(analysis.bc ?? {}).flatMap(([task, sets]) =>
    Object.entries(sets).map(([set, groups]) => h("tr", {}, h("td", {}, `${task} · ${set}`), comparisonCells(groups, groups.summaries.natural?.n ?? 0))),
  );
  return h(
    "section",
    { class: "card", "aria-labelledby": "analysis-title", id: "analysis" },
    h("h2", { id: "analysis-title" }, "Analysis"),
    h("p", { class: "muted" }, "e_dev per task: natural vs active, paired t-test over the participants with both blocks complete; population SD; Cohen's d."),
    comparisonTable("analysis-tasks", "Task", ["natural", "active"], taskRows),
    pending ? h("p", { class: "muted", id: "analysis-pending" }, `${NOT_YET}: the paired test needs two participants with complete natural and active blocks of a task.`) : null,
    h("h3", {}, "Questionnaire (by the condition met first)"),
    itemRows.length === 0
      ? h("p", { class: "muted", id: "questionnaire-pending" }, `${NOT_YET}: no questionnaire answered.`)
      : [
          comparisonTable("analysis-questionnaire", "Item", ["natural first", "active first"], itemRows),
          analysis.questionnaire.some((i) => i.comparison === null) ? h("p", { class: "muted" }, `${NOT_YET} for some items: the test needs two answers in each group.`) : null,
        ],
    bcRows.length === 0 ? null : [h("h3", {}, "Behavioural cloning (landing error e_dist, m)"), comparisonTable("analysis-bc", "Task · test set", ["natural", "active"], bcRows)],
  );
}

function overviewTable(study: Study, participants: Participant[], exported: ExportJson, analysis: StudyAnalysis): HTMLElement {
  const protocol = study.protocol;
  const byId = new Map(exported.participants.map((p) => [p.id, p]));
  const columns = protocol.conditions.flatMap((c) => protocol.tasks.map((t) => [c, t.id] as const));
  const total = columns.length * protocol.demonstrations_per_block;
  const rows = participants.map((p) => {
    const record = byId.get(p.id);
    const done = record?.demonstrations.filter((d) => d.phase === "block" && d.valid && d.voided_at === null).length ?? 0;
    const cells = columns.map(([c, t]) => h("td", { class: "num" }, fmt(analysis.tasks[t]?.deviation?.deviations[c]?.[String(p.ordinal)])));
    return h(
      "tr",
      { "data-participant": p.code },
      h("td", {}, p.ordinal),
      h("td", {}, h("code", {}, p.code)),
      h("td", {}, orderText(p.condition_order)),
      h("td", {}, orderText(p.task_order)),
      h("td", {}, p.state),
      h("td", { class: "num" }, h("progress", { max: total, value: done, "aria-label": `${done} of ${total}` }), ` ${done}/${total}`),
      cells,
      h("td", {}, h("a", { href: `#/participants/${p.id}`, class: "button" }, p.state === "done" || p.state === "withdrawn" ? "Open" : "Run session")),
    );
  });
  return h(
    "table",
    { class: "table", id: "participants" },
    h(
      "thead",
      {},
      h("tr", {}, h("th", { rowspan: 2 }, "#"), h("th", { rowspan: 2 }, "Code"), h("th", { rowspan: 2 }, "Conditions"), h("th", { rowspan: 2 }, "Tasks"), h("th", { rowspan: 2 }, "State"), h("th", { rowspan: 2 }, "Progress"), h("th", { colspan: columns.length }, "e_dev of complete blocks (lower is closer to the target)"), h("th", { rowspan: 2 }, "")),
      h("tr", {}, columns.map(([c, t]) => h("th", {}, `${c} · ${t}`))),
    ),
    h("tbody", {}, rows),
    h("tfoot", {}, h("tr", {}, h("th", { colspan: 6 }, "M (SD) over participants"), columns.map(([c, t]) => h("td", { class: "num" }, meanSd(analysis.tasks[t]?.deviation?.summaries[c]))), h("td", {}))),
  );
}

export async function renderStudy(view: HTMLElement, studyId: number): Promise<() => void> {
  const [study, participants, exported, analysis] = await Promise.all([api.study(studyId), api.participants(studyId), api.exportJson(studyId), api.analysis(studyId)]);
  const protocol = study.protocol;
  const status = h("p", { role: "status", "aria-live": "polite", class: "muted" });
  const enrolled = h("div", { id: "enrolled", role: "status", "aria-live": "polite" });
  const refresh = (): void => {
    void renderStudy(view, studyId);
  };
  const showEnrolled = (p: Participant): void => {
    void renderStudy(view, studyId).then(() => {
      const card = document.getElementById("enrolled");
      if (card === null) return;
      replace(
        card,
        h(
          "div",
          { class: "notice notice-ok" },
          h("strong", {}, `Enrolled ${p.code}. `),
          `Conditions: ${orderText(p.condition_order)}. Tasks: ${orderText(p.task_order)}. `,
          h("a", { href: `#/participants/${p.id}`, class: "button primary", id: "run-new" }, "Run this session"),
        ),
      );
    });
  };
  replace(
    view,
    h("p", { class: "crumbs" }, h("a", { href: "#/studies" }, "Studies"), " / ", `Study ${study.id}`),
    h("h1", {}, study.name),
    h(
      "section",
      { class: "card" },
      h(
        "p",
        {},
        `Tasks: ${protocol.tasks.map((t) => t.label).join(", ")}. Conditions: ${protocol.conditions.join(", ")}. `,
        `${protocol.demonstrations_per_block} demonstrations per block; valid area ${protocol.feature.low}–${protocol.feature.high} m in ${protocol.feature.interval} m intervals; planner ${protocol.planner.kind}; protocol v${study.protocol_version} `,
        h("code", { title: study.protocol_checksum }, study.protocol_checksum.slice(0, 12)),
        study.frozen ? " (frozen)" : "",
      ),
      h(
        "div",
        { class: "row" },
        h("span", {}, "Export: "),
        h("button", { type: "button", onclick: () => download(study.id, "csv", status) }, "CSV"),
        h("button", { type: "button", onclick: () => download(study.id, "json", status) }, "JSON"),
        h("button", { type: "button", onclick: () => download(study.id, "paper", status) }, "Paper zip"),
        h("button", { type: "button", class: "link", onclick: refresh }, "Refresh"),
      ),
      status,
    ),
    h("section", { class: "card", "aria-labelledby": "enrol-title" }, h("h2", { id: "enrol-title" }, "Enrol"), enrolForm(study, showEnrolled), enrolled),
    h(
      "section",
      { class: "card", "aria-labelledby": "participants-title" },
      h("h2", { id: "participants-title" }, `Participants (${participants.length})`),
      participants.length === 0 ? h("p", { class: "muted" }, "Nobody enrolled yet.") : h("div", { class: "scroll" }, overviewTable(study, participants, exported, analysis)),
    ),
    analysisSection(study, analysis),
  );
  return () => undefined;
}
