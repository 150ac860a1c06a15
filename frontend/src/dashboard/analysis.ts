// The study's analysis: e_dev natural vs active per task, the questionnaire by the condition met
// first, and behavioural cloning's landing error, each as M (SD), t(df), p, d and n.

import type { ComparedGroups, Comparison, Study, StudyAnalysis, Summary } from "../api";
import { h } from "../dom";

export function fmt(value: number | null | undefined, digits = 3): string {
  return value === null || value === undefined ? "—" : value.toFixed(digits);
}

const NOT_YET = "not enough data yet";

export function meanSd(summary: Summary | undefined): string {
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
  // Focusable: on a phone the table scrolls sideways, which the keyboard must reach too.
  return h(
    "div",
    { class: "scroll", tabindex: "0", role: "region", "aria-label": `${first} table` },
    h(
      "table",
      { class: "table", id },
      h(
        "thead",
        {},
        h(
          "tr",
          {},
          h("th", {}, first),
          h("th", {}, `${groups[0]} M (SD)`),
          h("th", {}, `${groups[1]} M (SD)`),
          h("th", {}, "t(df)"),
          h("th", {}, "p"),
          h("th", {}, "d"),
          h("th", {}, "n"),
        ),
      ),
      h("tbody", {}, rows),
    ),
  );
}

/** How many answers the experimenter left out of the questionnaire's analysis, if any. */
function excludedNote(analysis: StudyAnalysis): HTMLElement | null {
  const excluded = analysis.questionnaire_answers.excluded;
  if (excluded === 0) return null;
  return h(
    "p",
    { class: "muted", id: "questionnaire-excluded" },
    `${excluded} answer${excluded === 1 ? "" : "s"} excluded from this analysis (see Questionnaire answers).`,
  );
}

export function analysisSection(study: Study, analysis: StudyAnalysis): HTMLElement {
  const taskRows = study.protocol.tasks.map((task) => {
    const deviation = analysis.tasks[task.id]?.deviation ?? null;
    const n = deviation?.paired_participants.length ?? 0;
    return h("tr", { "data-task": task.id }, h("td", {}, task.label), comparisonCells(deviation, n));
  });
  const pending = study.protocol.tasks.some((t) => (analysis.tasks[t.id]?.deviation?.comparison ?? null) === null);
  const items = new Map((study.protocol.questionnaire?.items ?? []).map((i) => [i.id, i.text]));
  const itemRows = analysis.questionnaire.map((item) => {
    const n = Object.values(item.summaries).reduce((sum, s) => sum + s.n, 0);
    return h(
      "tr",
      { "data-item": item.item },
      h("td", { class: "question" }, items.get(item.item) ?? item.item),
      comparisonCells(item, n),
    );
  });
  const bcRows = Object.entries(analysis.bc ?? {}).flatMap(([task, sets]) =>
    Object.entries(sets).map(([set, groups]) =>
      h("tr", {}, h("td", {}, `${task} · ${set}`), comparisonCells(groups, groups.summaries.natural?.n ?? 0)),
    ),
  );
  return h(
    "section",
    { class: "card", "aria-labelledby": "analysis-title", id: "analysis" },
    h("h2", { id: "analysis-title" }, "Analysis"),
    h(
      "p",
      { class: "muted" },
      "e_dev per task: natural vs active, paired t-test over the participants with both blocks complete; population SD; Cohen's d.",
    ),
    comparisonTable("analysis-tasks", "Task", ["natural", "active"], taskRows),
    pending
      ? h(
          "p",
          { class: "muted", id: "analysis-pending" },
          `${NOT_YET}: the paired test needs two participants with complete natural and active blocks of a task.`,
        )
      : null,
    h("h3", {}, "Questionnaire (by the condition met first)"),
    itemRows.length === 0
      ? h("p", { class: "muted", id: "questionnaire-pending" }, `${NOT_YET}: no questionnaire answered.`)
      : [
          comparisonTable("analysis-questionnaire", "Question", ["natural first", "active first"], itemRows),
          analysis.questionnaire.some((i) => i.comparison === null)
            ? h("p", { class: "muted" }, `${NOT_YET} for some items: the test needs two answers in each group.`)
            : null,
        ],
    excludedNote(analysis),
    bcRows.length === 0
      ? null
      : [
          h("h3", {}, "Behavioural cloning (landing error e_dist, m)"),
          comparisonTable("analysis-bc", "Task · test set", ["natural", "active"], bcRows),
        ],
  );
}
