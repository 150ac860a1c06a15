// The sections of the run-a-session page, each re-filled from the last load: progress, the
// instruction, familiarisation, the block's histogram, the planner's belief, the last entries,
// the questionnaire step, the session controls and the notice of throws not yet sent.

import QRCode from "qrcode";
import { api, type Demonstration, type Instruction, type Study } from "../api";
import { h, metres, replace } from "../dom";
import { histogram } from "../histogram";
import { confirmAction } from "./confirm-dialog";
import { cellsChart, sidewaysLine } from "./lateral";
import { waitingInstruction } from "./planner-state";
import {
  failed,
  intervalRange,
  type Page,
  type State,
  stepLabel,
  stepName,
  unsentCount,
  version,
} from "./session-page";
import { vizLink } from "./viz-link";
import { openVoid } from "./void-dialog";

function title(text: string | null): string {
  return text === null ? "" : text.charAt(0).toUpperCase() + text.slice(1);
}

/** What the experimenter does with the robot, relative to the task's target area. */
function robotAction(next: Instruction): string {
  const offset = Math.abs(next.base_offset_m ?? 0);
  if (next.toward_target_area === null || next.toward_target_area === undefined || offset < 0.0005)
    return "Robot stays where it is";
  return `Move the robot ${offset.toFixed(2)} m ${next.toward_target_area ? "toward" : "away from"} the target area`;
}

/** What the participant is told in this step (paper §IV-B: natural aims at the valid area,
 * active at the fixed target area; the interval the planner asks for is not theirs to know). */
function participantLine(page: Page, next: Instruction, state: string): string {
  const { low, high } = page.study.protocol.feature;
  if (state === "block" && next.condition === "active") return "Throw the ball at the target landing area.";
  return `Throw the ball into the valid landing area (${low.toFixed(2)}–${high.toFixed(2)} m).`;
}

/** A value with its sign, never "-0.00". */
function signed(value: number): string {
  const text = Math.abs(value).toFixed(2);
  if (Number(text) === 0) return text;
  return `${value < 0 ? "−" : "+"}${text}`;
}

function clock(seconds: number): string {
  const s = Math.max(0, Math.floor(seconds));
  return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, "0")}`;
}

/** Whether ``url`` names this computer only (localhost, 127.0.0.0/8, ::1). */
const LOOPBACK_V4 = /^127\./;

function loopback(url: string): boolean {
  const host = new URL(url).hostname;
  return host === "localhost" || host.endsWith(".localhost") || host === "[::1]" || LOOPBACK_V4.test(host);
}

/** Absolute questionnaire link (the server may give a path only). */
function absolute(url: string): string {
  return new URL(url, location.origin).toString();
}

/** Target counts per interval when the protocol's target is known here. */
export function targetCounts(study: Study, n: number): number[] | null {
  const t = study.protocol.target;
  if (t.kind === "counts" && t.counts) return t.counts;
  if (t.kind === "uniform") return Array.from({ length: n }, () => study.protocol.demonstrations_per_block / n);
  return null;
}

export function renderProgress(page: Page, s: State): void {
  const step = s.session.current_step;
  const next = s.session.next;
  const k = next.demonstration_number;
  replace(
    page.el.progress,
    h(
      "div",
      { class: "progress-head" },
      h("span", { class: "code" }, s.participant.code),
      h("span", { class: `state state-${s.session.state}`, id: "session-state" }, s.session.state),
      step?.condition ? h("span", { class: "pill" }, `Condition: ${step.condition}`) : null,
      step?.task ? h("span", { class: "pill" }, `Task: ${step.task}`) : null,
      k !== null && next.demonstrations_needed !== null && s.session.state === "block"
        ? h(
            "span",
            { class: "pill strong", id: "k-of-n" },
            `Demonstration ${Math.min(k, next.demonstrations_needed)} of ${next.demonstrations_needed}`,
          )
        : null,
    ),
    h(
      "ol",
      { class: "steps", "aria-label": "Steps" },
      s.session.steps.map((st) => {
        const current = step?.index === st.index;
        const label = stepLabel(st);
        const count = st.kind === "block" ? ` ${st.valid}/${page.study.protocol.demonstrations_per_block}` : "";
        return h(
          "li",
          {
            class: `step ${st.complete ? "done" : ""} ${current ? "current" : ""}`,
            "aria-current": current ? "step" : null,
          },
          label + count,
        );
      }),
    ),
  );
}

/** The headline of a session that takes no throw: its kicker, headline and one more line. */
function restingInstruction(page: Page, st: string): (HTMLElement | null)[] {
  const headline = (text: string): HTMLElement => h("p", { class: "headline", id: "headline" }, text);
  if (st === "questionnaire")
    return [
      h("p", { class: "kicker" }, "Questionnaire"),
      headline("Hand over the questionnaire"),
      h("p", {}, "The session continues once the participant has submitted it."),
    ];
  if (st === "paused")
    return [
      h("p", { class: "kicker" }, "Paused"),
      headline("Session paused"),
      h("p", {}, "Resume to continue where it stopped."),
    ];
  if (st === "done")
    return [
      h("p", { class: "kicker" }, "Done"),
      headline("Session complete"),
      h("p", {}, h("a", { href: `#/studies/${page.study.id}` }, "Back to the study overview")),
    ];
  return [h("p", { class: "kicker" }, title(st)), headline(st === "withdrawn" ? "Participant withdrawn" : title(st))];
}

export function renderInstruction(page: Page, s: State): void {
  const next = s.session.next;
  const st = s.session.state;
  if (st !== "familiarisation" && st !== "block") {
    replace(page.el.instruction, restingInstruction(page, st));
    return;
  }
  if (next.planner !== null && next.planner !== undefined) {
    replace(page.el.instruction, ...waitingInstruction(next, next.planner));
    return;
  }
  const where =
    next.base_position_m === null
      ? null
      : h(
          "p",
          { class: "where" },
          `Robot base at ${metres(next.base_position_m)} — ${metres(next.robot_to_target_m)} from the target area`,
          next.clamped ? h("strong", {}, " (at its travel limit)") : null,
        );
  const kicker =
    st === "familiarisation"
      ? `Familiarisation · ${title(next.task)} throwing`
      : `${title(next.condition)} collection · ${title(next.task)} throwing`;
  const bounds = next.target_interval_m;
  const planner =
    st === "block"
      ? h(
          "p",
          { class: "target", id: "target-interval" },
          bounds
            ? `For you, not the participant: the planner asks for a landing at ${bounds[0].toFixed(2)}–${bounds[1].toFixed(2)} m from the robot.`
            : "Natural collection: the robot stays; the participant throws as they like.",
        )
      : null;
  replace(
    page.el.instruction,
    h("p", { class: "kicker" }, kicker),
    h("p", { class: "headline", id: "headline" }, robotAction(next)),
    where,
    sidewaysLine(s),
    h(
      "p",
      { class: "tell", id: "tell" },
      h("span", { class: "tell-label" }, "Tell the participant: "),
      participantLine(page, next, st),
    ),
    planner,
  );
}

export function renderFamiliarisation(page: Page, s: State): void {
  const section = page.el.familiarisation;
  const f = s.session.next.familiarisation;
  window.clearInterval(page.timer);
  section.hidden = s.session.state !== "familiarisation" || f === null;
  if (section.hidden || f === null) return;
  const time = h("span", { id: "fam-timer", class: "timer" });
  const tick = (): void => {
    const elapsed = f.started_at === null ? 0 : f.elapsed_s + (performance.now() - s.fetchedAt) / 1000;
    const up = elapsed >= f.time_limit_s;
    time.textContent = `${clock(elapsed)} of ${clock(f.time_limit_s)}${up ? " — time is up: end the familiarisation" : ""}`;
    time.classList.toggle("warn", up);
  };
  tick();
  page.timer = window.setInterval(tick, 1000);
  const end = async (): Promise<void> => {
    const asked = version(page);
    const ok = await confirmAction(page.el.dialog, {
      title: "End familiarisation now?",
      text: `${f.consecutive_valid} of ${f.needed} consecutive valid throws so far. The session moves on to the next step; this cannot be undone.`,
      confirm: "End familiarisation",
      cancel: "Keep practising",
    });
    if (ok === null) return;
    api
      .step(page.participantId, asked, "familiarisation/end", "ended by the experimenter")
      .then(() => page.load())
      .catch((e: unknown) => failed(page, e));
  };
  replace(
    section,
    h("h2", {}, "Familiarisation"),
    h(
      "p",
      { class: "fam-count" },
      h("strong", { id: "fam-consecutive" }, `${f.consecutive_valid} of ${f.needed}`),
      " consecutive throws inside the valid area",
    ),
    h(
      "p",
      {},
      `Throws so far: ${f.throws}. Timer: `,
      time,
      f.started_at === null ? " (starts with the first throw)" : "",
    ),
    h("button", { type: "button", id: "end-familiarisation", onclick: () => void end() }, "End familiarisation now"),
  );
}

export function renderChart(page: Page, s: State): void {
  const step = s.session.current_step;
  if (step === null || step.kind === "questionnaire") {
    replace(page.el.chart, h("h2", {}, "Landing distances"), h("p", { class: "muted" }, "No block in progress."));
    return;
  }
  const n = page.n;
  const mineNow = s.demonstrations.filter((d) => d.step_index === step.index && d.voided_at === null);
  const counts = Array.from({ length: n }, () => 0);
  let outside = 0;
  for (const d of mineNow) {
    if (d.valid && d.interval !== null && d.interval < n) counts[d.interval] = (counts[d.interval] ?? 0) + 1;
    else outside += 1;
  }
  const isBlock = step.kind === "block";
  const cells =
    page.lateral === null
      ? null
      : cellsChart(page, s, isBlock ? targetCounts(page.study, page.n * page.lateral.n) : null);
  replace(
    page.el.chart,
    h("h2", {}, isBlock ? `This block: ${step.condition} · ${step.task}` : `Practice: ${step.task}`),
    cells ??
      histogram({
        edges: page.edges,
        counts,
        target: isBlock ? targetCounts(page.study, n) : null,
        outside,
        highlight: s.session.next.target_interval,
      }),
  );
}

export function renderBelief(page: Page, s: State): void {
  const b = s.session.next.planner_belief;
  page.el.belief.hidden = b === null || b === undefined;
  if (b === null || b === undefined) return;
  const m = page.study.protocol.feature.interval;
  replace(
    page.el.belief,
    h("h2", {}, "What the planner believes about this teacher"),
    h(
      "dl",
      { class: "belief" },
      h("dt", {}, "Bias"),
      h(
        "dd",
        { id: "belief-bias" },
        `${signed(b.bias_mean)} ± ${b.bias_sd.toFixed(2)} intervals (${signed(b.bias_mean * m)} m; ${b.bias_mean < -0.005 ? "lands short" : b.bias_mean > 0.005 ? "lands long" : "on target"})`,
      ),
      h("dt", {}, "Spread"),
      h(
        "dd",
        { id: "belief-spread" },
        `${b.spread_mean.toFixed(2)} ± ${b.spread_sd.toFixed(2)} intervals (${(b.spread_mean * m).toFixed(2)} m)`,
      ),
      h("dt", {}, "From"),
      h(
        "dd",
        { id: "belief-observations" },
        `${Math.round(b.observations)} observed throw${Math.round(b.observations) === 1 ? "" : "s"}`,
      ),
    ),
  );
}

/** Whether ``section`` already shows what ``key`` describes; if not, remember that it will.
 * A section re-built on every load would swap its buttons under the experimenter's click. */
function unchanged(section: HTMLElement, key: string): boolean {
  if (section.dataset.shows === key) return true;
  section.dataset.shows = key;
  return false;
}

/** Why a throw's kinesthetic recording was lost, as its status shows it (nothing: none was). */
const RECORDING_LOST = {
  connection: "the robot's connection was lost",
  detached: "the robot was detached",
  taken_over: "another session took the robot",
  restarted: "the server was restarted",
} as const;

function recordingLost(lost: keyof typeof RECORDING_LOST | null | undefined): HTMLElement | null {
  if (lost === null || lost === undefined) return null;
  return h("span", { class: "recording-lost" }, ` · no trajectory: ${RECORDING_LOST[lost]}`);
}

/** A throw re-entered in another step than it was typed under says which (nothing: it was not). */
function reEnteredFrom(s: State, stepIndex: number | null | undefined): HTMLElement | null {
  if (stepIndex === null || stepIndex === undefined) return null;
  return h("span", { class: "re-entered-from" }, ` · re-entered from ${stepName(s, stepIndex)}`);
}

function entryStatus(d: Demonstration): string {
  if (d.voided_at) return `void: ${d.void_reason ?? ""}`;
  return d.valid ? "valid" : "invalid";
}

/** One row of the entries table: the entry, its step, value, interval, status and correction. */
function entryRow(page: Page, s: State, d: Demonstration): HTMLTableRowElement {
  return h(
    "tr",
    { class: d.voided_at ? "voided" : "", "data-id": d.id },
    h("td", {}, d.id),
    h("td", {}, `${d.phase === "block" ? d.condition : "practice"} · ${d.task}`),
    h("td", { class: "num" }, d.landing_distance_m === null ? "—" : metres(d.landing_distance_m, 3)),
    h("td", { class: "num" }, d.interval === null ? "—" : intervalRange(page.edges, d.interval)),
    h("td", {}, entryStatus(d), recordingLost(d.recording_lost), reEnteredFrom(s, d.re_entered_from_step_index)),
    h(
      "td",
      {},
      d.voided_at
        ? ""
        : h(
            "button",
            {
              type: "button",
              class: "small",
              onclick: () => openVoid(page, d),
              "aria-label": `Void / re-enter entry ${d.id}`,
            },
            "Void / re-enter",
          ),
    ),
  );
}

export function renderEntries(page: Page, s: State): void {
  const last = [...s.demonstrations].reverse().slice(0, 8);
  if (unchanged(page.el.entries, last.map((d) => `${d.id}${d.voided_at ? "v" : ""}`).join(","))) return;
  replace(
    page.el.entries,
    h("h2", {}, "Last entries"),
    last.length === 0
      ? h("p", { class: "muted" }, "No entry yet.")
      : h(
          "div",
          { class: "scroll" },
          h(
            "table",
            { class: "table", id: "entries-table" },
            h(
              "thead",
              {},
              h(
                "tr",
                {},
                h("th", { title: "The entry's id: practice and invalid throws are entries too" }, "Entry"),
                h("th", {}, "Step"),
                h("th", {}, "Distance"),
                h("th", {}, "Interval"),
                h("th", {}, "Status"),
                h("th", {}, h("span", { class: "visually-hidden" }, "Correction")),
              ),
            ),
            h(
              "tbody",
              {},
              last.map((d) => entryRow(page, s, d)),
            ),
          ),
        ),
  );
}

export function renderQuestionnaire(page: Page, s: State): void {
  const section = page.el.questionnaire;
  section.hidden = s.session.state !== "questionnaire";
  if (section.hidden) return;
  const url = absolute(s.participant.questionnaire_url);
  if (page.qrFor === url) return;
  page.qrFor = url;
  const qr = h("div", { class: "qr", id: "qr", role: "img", "aria-label": "QR code of the questionnaire link" });
  QRCode.toString(url, { type: "svg", margin: 1, width: 220 })
    .then((svg: string) => {
      qr.innerHTML = svg; // generated by the qrcode library from the URL, not from the server's HTML
    })
    .catch(() => undefined);
  replace(
    section,
    h("h2", {}, "Questionnaire"),
    h("p", {}, "Hand the participant a tablet or phone with this link (or let them scan the code):"),
    h("p", {}, h("a", { href: url, target: "_blank", rel: "noopener", id: "questionnaire-link" }, url)),
    loopback(url)
      ? h(
          "p",
          { class: "notice notice-warn", id: "questionnaire-loopback", role: "alert" },
          "This link points to this computer itself: a tablet or phone cannot open it. Set DEMOSHAPE_PUBLIC_URL to the address the tablet reaches this server at (for example http://192.168.1.20:8000), restart the server, and reload this page.",
        )
      : null,
    qr,
    h("button", { type: "button", onclick: () => void page.load() }, "Check whether it has been submitted"),
  );
}

export function renderControls(page: Page, s: State): void {
  const st = s.session.state;
  const over = st === "done" || st === "withdrawn";
  const act = (action: "pause" | "resume" | "withdraw", reason?: string): void => {
    api
      .step(page.participantId, version(page), action, reason)
      .then(() => page.load())
      .catch((e: unknown) => failed(page, e));
  };
  const withdraw = async (): Promise<void> => {
    const reason = await confirmAction(page.el.dialog, {
      title: `Withdraw ${s.participant.code}?`,
      text: "Withdrawal is final: the session takes no more throws. The data stays stored unless an admin erases it.",
      confirm: "Withdraw participant",
      cancel: "Cancel",
      reason: "Reason (required)",
    });
    if (reason) act("withdraw", reason);
  };
  if (unchanged(page.el.controls, st)) return;
  replace(
    page.el.controls,
    st === "paused"
      ? h("button", { type: "button", id: "resume", onclick: () => act("resume") }, "Resume")
      : over
        ? null
        : h("button", { type: "button", id: "pause", onclick: () => act("pause") }, "Pause"),
    over
      ? null
      : h(
          "button",
          { type: "button", class: "danger", id: "withdraw", onclick: () => void withdraw() },
          "Withdraw participant",
        ),
    vizLink(s.participant.id),
  );
}

export function renderUnsent(page: Page): void {
  const count = unsentCount(page);
  page.el.unsent.hidden = count === 0;
  page.el.unsent.textContent =
    count === 0
      ? ""
      : `${count} ${count === 1 ? "entry" : "entries"} of this participant not yet sent — the instruction above updates once they reach the server.`;
}
