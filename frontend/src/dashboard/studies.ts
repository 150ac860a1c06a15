// Studies: list (with participant counts, rename and archive), create (preset or protocol form),
// overview with enrolment, progress, e_dev, exports (the forms are in forms.ts, the rename and
// archive dialogs in study-admin.ts, the analysis section in analysis.ts).

import { api, type ExportFormat, type ExportJson, type Participant, type Study, type StudyAnalysis } from "../api";
import { h, replace } from "../dom";
import { analysisSection, fmt, meanSd } from "./analysis";
import { exclusionsSection } from "./exclusions";
import { enrolForm, errorText, orderText, protocolForm } from "./forms";
import { plannerCell, plannerNotice } from "./planner-state";
import { archiveStudy, countsText, renameStudy } from "./study-admin";

/** The file name in a Content-Disposition header. */
const FILENAME = /filename="([^"]+)"/;

type Action = "rename" | "archive" | "unarchive";
type Act = (study: Study, action: Action) => void;

function actionButton(study: Study, action: Action, act: Act): HTMLElement {
  const label = { rename: "Rename", archive: "Archive", unarchive: "Unarchive" }[action];
  return h(
    "button",
    {
      type: "button",
      class: "small",
      id: `${action}-${study.id}`,
      "aria-label": `${label} study ${study.id}`,
      onclick: () => act(study, action),
    },
    label,
  );
}

function studiesTable(studies: Study[], act: Act): HTMLElement {
  return h(
    "table",
    { class: "table", id: "studies" },
    h(
      "thead",
      {},
      h(
        "tr",
        {},
        h("th", {}, "Id"),
        h("th", {}, "Name"),
        h("th", {}, "Planner"),
        h("th", {}, "Created"),
        h("th", {}, "Participants"),
        h("th", { class: "sticky-action" }, h("span", { class: "visually-hidden" }, "Actions")),
      ),
    ),
    h(
      "tbody",
      {},
      studies.map((s) =>
        h(
          "tr",
          { "data-study": s.id },
          h("td", {}, s.id),
          h("td", {}, h("a", { href: `#/studies/${s.id}` }, s.name)),
          h("td", { class: "planner" }, plannerCell(s)),
          h("td", {}, new Date(s.created_at).toLocaleString()),
          h("td", { class: "counts" }, countsText(s)),
          h(
            "td",
            { class: "actions sticky-action" },
            h("div", { class: "row" }, actionButton(s, "rename", act), actionButton(s, "archive", act)),
          ),
        ),
      ),
    ),
  );
}

function archivedTable(studies: Study[], act: Act): HTMLElement {
  return h(
    "table",
    { class: "table", id: "archived-studies" },
    h(
      "thead",
      {},
      h(
        "tr",
        {},
        h("th", {}, "Id"),
        h("th", {}, "Name"),
        h("th", {}, "Archived"),
        h("th", {}, "Participants"),
        h("th", { class: "sticky-action" }, h("span", { class: "visually-hidden" }, "Actions")),
      ),
    ),
    h(
      "tbody",
      {},
      studies.map((s) =>
        h(
          "tr",
          { "data-study": s.id, class: "archived" },
          h("td", {}, s.id),
          h("td", {}, h("a", { href: `#/studies/${s.id}` }, s.name), " ", h("span", { class: "pill" }, "archived")),
          h("td", {}, s.archived_at === null ? "—" : new Date(s.archived_at).toLocaleString()),
          h("td", { class: "counts" }, countsText(s)),
          h("td", { class: "actions sticky-action" }, actionButton(s, "unarchive", act)),
        ),
      ),
    ),
  );
}

/** After an action: what the status line says and which control gets the focus. */
interface Outcome {
  message: string;
  focus: string;
}

function acting(view: HTMLElement, dialog: HTMLDialogElement, status: HTMLElement): Act {
  return (study, action) => {
    const done = (changed: Study | null, message: (s: Study) => string, focus: (s: Study) => string): void => {
      if (changed === null) {
        document.getElementById(`${action}-${study.id}`)?.focus();
        return;
      }
      void renderStudies(view, { message: message(changed), focus: focus(changed) });
    };
    const failed = (e: unknown): void => {
      status.textContent = errorText(e);
    };
    if (action === "rename") {
      void renameStudy(dialog, study).then((s) =>
        done(
          s,
          (r) => `Study ${r.id} renamed “${r.name}”.`,
          (r) => `rename-${r.id}`,
        ),
      );
    } else if (action === "archive") {
      archiveStudy(dialog, study)
        .then((s) =>
          done(
            s,
            (r) => `Study ${r.id} archived: it takes no enrolment until it is unarchived.`,
            (r) => `unarchive-${r.id}`,
          ),
        )
        .catch(failed);
    } else {
      api
        .updateStudy(study.id, { archived: false })
        .then((s) =>
          done(
            s,
            (r) => `Study ${r.id} unarchived.`,
            (r) => `archive-${r.id}`,
          ),
        )
        .catch(failed);
    }
  };
}

export async function renderStudies(view: HTMLElement, after?: Outcome): Promise<() => void> {
  const every = await api.studies(true);
  const studies = every.filter((s) => !s.archived);
  const archived = every.filter((s) => s.archived);
  const status = h("p", { role: "status", "aria-live": "polite", class: "muted", id: "studies-status" });
  const dialog = h("dialog", { id: "study-dialog", "aria-labelledby": "dialog-title" });
  const act = acting(view, dialog, status);
  const open = (study: Study): void => {
    location.hash = `#/studies/${study.id}`;
  };
  const created = h("p", { role: "status", "aria-live": "polite", class: "muted" });
  const preset = h(
    "button",
    { type: "button", class: "primary", id: "create-preset" },
    "Create from the paper-ballthrow preset",
  );
  preset.addEventListener("click", () => {
    created.textContent = "Creating (solving the planner)…";
    preset.disabled = true;
    api
      .createStudy({ preset: "paper-ballthrow" })
      .then(open)
      .catch((e: unknown) => {
        created.textContent = errorText(e);
        preset.disabled = false;
      });
  });
  const adaptive = h("button", { type: "button", id: "create-adaptive" }, "…or its variant with the adaptive planner");
  adaptive.addEventListener("click", () => {
    created.textContent = "Creating…";
    api
      .createStudy({ preset: "paper-ballthrow-adaptive" })
      .then(open)
      .catch((e: unknown) => {
        created.textContent = errorText(e);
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
        ? h("p", { class: "muted" }, archived.length === 0 ? "No study yet." : "Every study is archived.")
        : studiesTable(studies, act),
      status,
    ),
    archived.length === 0
      ? null
      : h(
          "section",
          { class: "card", "aria-labelledby": "archived-title" },
          h("h2", { id: "archived-title" }, `Archived studies (${archived.length})`),
          archivedTable(archived, act),
        ),
    h(
      "section",
      { class: "card", "aria-labelledby": "create-title" },
      h("h2", { id: "create-title" }, "New study"),
      h("div", { class: "row" }, preset, adaptive),
      created,
      h("details", {}, h("summary", {}, "…or create from a protocol form"), protocolForm(open)),
    ),
    dialog,
  );
  if (after !== undefined) {
    status.textContent = after.message;
    document.getElementById(after.focus)?.focus();
  }
  return () => undefined;
}

function download(studyId: number, format: ExportFormat, status: HTMLElement): void {
  status.textContent = `Preparing the ${format} export…`;
  api
    .exportFile(studyId, format)
    .then(({ file, disposition }) => {
      const name = FILENAME.exec(disposition)?.[1] ?? `study-${studyId}.${format}`;
      const url = URL.createObjectURL(file);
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

function overviewTable(
  study: Study,
  participants: Participant[],
  exported: ExportJson,
  analysis: StudyAnalysis,
): HTMLElement {
  const protocol = study.protocol;
  const byId = new Map(exported.participants.map((p) => [p.id, p]));
  const columns = protocol.conditions.flatMap((c) => protocol.tasks.map((t) => [c, t.id] as const));
  const total = columns.length * protocol.demonstrations_per_block;
  const rows = participants.map((p) => {
    const record = byId.get(p.id);
    const done =
      record?.demonstrations.filter((d) => d.phase === "block" && d.valid && d.voided_at === null).length ?? 0;
    const cells = columns.map(([c, t]) =>
      h("td", { class: "num" }, fmt(analysis.tasks[t]?.deviation?.deviations[c]?.[String(p.ordinal)])),
    );
    return h(
      "tr",
      { "data-participant": p.code },
      h("td", {}, p.ordinal),
      h("td", {}, h("code", {}, p.code)),
      h("td", {}, orderText(p.condition_order)),
      h("td", {}, orderText(p.task_order)),
      h("td", {}, p.state),
      h(
        "td",
        { class: "num" },
        h("progress", { max: total, value: done, "aria-label": `${done} of ${total}` }),
        ` ${done}/${total}`,
      ),
      cells,
      h(
        "td",
        { class: "sticky-action" },
        h(
          "a",
          { href: `#/participants/${p.id}`, class: "button" },
          p.state === "done" || p.state === "withdrawn" ? "Open" : "Run session",
        ),
      ),
    );
  });
  return h(
    "table",
    { class: "table", id: "participants" },
    h(
      "thead",
      {},
      h(
        "tr",
        {},
        h("th", { rowspan: 2 }, "#"),
        h("th", { rowspan: 2 }, "Code"),
        h("th", { rowspan: 2 }, "Conditions"),
        h("th", { rowspan: 2 }, "Tasks"),
        h("th", { rowspan: 2 }, "State"),
        h("th", { rowspan: 2 }, "Progress"),
        h("th", { colspan: columns.length, class: "wrap" }, "e_dev of complete blocks (lower is closer to the target)"),
        h("th", { rowspan: 2, class: "sticky-action" }, h("span", { class: "visually-hidden" }, "Session")),
      ),
      h(
        "tr",
        {},
        columns.map(([c, t]) => h("th", { class: "wrap" }, `${c} · ${t}`)),
      ),
    ),
    h("tbody", {}, rows),
    h(
      "tfoot",
      {},
      h(
        "tr",
        {},
        h("th", { colspan: 6 }, "M (SD) over participants"),
        columns.map(([c, t]) => h("td", { class: "num" }, meanSd(analysis.tasks[t]?.deviation?.summaries[c]))),
        h("td", { class: "sticky-action" }),
      ),
    ),
  );
}

/** The study's protocol in a sentence, its exports and a refresh. */
function studyCard(study: Study, refresh: () => void): HTMLElement {
  const protocol = study.protocol;
  const status = h("p", { role: "status", "aria-live": "polite", class: "muted" });
  return h(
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
      h("button", { type: "button", onclick: () => download(study.id, "questionnaire", status) }, "Questionnaire CSV"),
      h("button", { type: "button", class: "link", onclick: refresh }, "Refresh"),
    ),
    status,
  );
}

/** The notice of the planner on the study page shown last (its asking stops with the page). */
let stopPlannerNotice = (): void => undefined;

export async function renderStudy(view: HTMLElement, studyId: number): Promise<() => void> {
  const [study, participants, exported, analysis] = await Promise.all([
    api.study(studyId),
    api.participants(studyId),
    api.exportJson(studyId),
    api.analysis(studyId),
  ]);
  stopPlannerNotice();
  const planner = plannerNotice(study);
  stopPlannerNotice = planner.stop;
  const enrolled = h("div", { id: "enrolled", role: "status", "aria-live": "polite" });
  const refresh = (): void => {
    void renderStudy(view, studyId);
  };
  const decided = (focus: string): void => {
    void renderStudy(view, studyId).then(() => document.getElementById(focus)?.focus());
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
    study.archived
      ? h(
          "p",
          { class: "notice notice-warn", id: "archived-notice" },
          "This study is archived: it takes no enrolment. Unarchive it in the list of studies to enrol again.",
        )
      : null,
    planner.notice,
    studyCard(study, refresh),
    h(
      "section",
      { class: "card", "aria-labelledby": "enrol-title" },
      h("h2", { id: "enrol-title" }, "Enrol"),
      enrolForm(study, showEnrolled),
      enrolled,
    ),
    h(
      "section",
      { class: "card", "aria-labelledby": "participants-title" },
      h("h2", { id: "participants-title" }, `Participants (${participants.length})`),
      participants.length === 0
        ? h("p", { class: "muted" }, "Nobody enrolled yet.")
        : h("div", { class: "scroll" }, overviewTable(study, participants, exported, analysis)),
    ),
    analysisSection(study, analysis),
    exclusionsSection(exported.participants, analysis, decided),
  );
  return () => stopPlannerNotice();
}
