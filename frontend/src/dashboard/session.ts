// Run a session: the page's skeleton, its loads from the server and the throw entry; the
// sections themselves are in session-sections.ts.

import { api, type ShownInstruction } from "../api";
import { h, metres, replace } from "../dom";
import { enqueue, flush, onQueueChange, refuseHere, type Typed } from "../queue";
import { appliedRange, type Check, checkDistance, type Limits } from "../validate";
import { checkLateral, lateralField, lateralHelp, lateralLimits } from "./lateral";
import { renderNotStored } from "./not-stored";
import { plannerWait, retryWhileSolving, stopRetrying } from "./planner-state";
import { renderRobot, robotCard, robotWait, takeMovedByHand, wireRobot } from "./robot";
import {
  accepting,
  errorText,
  type Page,
  POSITION_UNKNOWN,
  positionUnknown,
  type Skeleton,
  type State,
  unsentCount,
  waitReason,
} from "./session-page";
import {
  renderBelief,
  renderChart,
  renderControls,
  renderEntries,
  renderFamiliarisation,
  renderInstruction,
  renderProgress,
  renderQuestionnaire,
  renderUnsent,
} from "./session-sections";
import { announce, briefingFor, type StepChange, stepChange } from "./step-change";

const REFRESH_FAILED = "Could not refresh from the server: ";
/** The entry's help: what to type, and the range a throw is counted valid in. */
function helpText(limits: Limits): string {
  const band =
    limits.tolerance > 0
      ? ` (${limits.low.toFixed(2)}–${limits.high.toFixed(2)} m and its ${limits.tolerance} m tolerance)`
      : "";
  return `Metres from the robot's standing position; valid ${appliedRange(limits)}${band}. Enter records it.`;
}

function skeleton(limits: Limits, lateral: Limits | null): Skeleton {
  const input = h("input", {
    id: "distance",
    name: "distance",
    inputmode: "decimal",
    autocomplete: "off",
    "aria-describedby": "distance-help",
    "aria-invalid": "false",
  });
  const help = h("p", { id: "distance-help", class: "help" }, helpText(limits));
  const record = h("button", { type: "submit", class: "primary big", id: "record" }, "Record throw");
  const invalid = h(
    "button",
    { type: "button", class: "big warn", id: "invalid-throw" },
    "Invalid throw (not measurable)",
  );
  const feedback = h("p", { id: "feedback", role: "status", "aria-live": "polite" });
  const wait = h("p", { id: "entry-wait", class: "notice notice-warn", role: "status", hidden: true });
  const side = lateral === null ? null : lateralField(lateral);
  const form = h(
    "form",
    // Hidden until the session has loaded: an Enter before then would have nowhere to go.
    {
      class: "card entry",
      id: "entry",
      "aria-label": side ? "Landing distance and lateral offset" : "Landing distance",
      hidden: true,
    },
    h("label", { for: "distance", class: "big-label" }, "Landing distance (m)"),
    h("div", { class: "entry-row" }, input, side ? null : record),
    help,
    side?.label ?? null,
    side ? h("div", { class: "entry-row" }, side.input, record) : null,
    side?.help ?? null,
    h("div", { class: "row" }, invalid),
    wait,
    feedback,
  );
  return {
    lateralInput: side?.input ?? null,
    lateralHelp: side?.help ?? null,
    progress: h("section", { class: "card progress", id: "progress", "aria-label": "Progress" }),
    instruction: h("section", {
      class: "instruction",
      id: "instruction",
      "aria-live": "polite",
      "aria-label": "Instruction",
    }),
    input,
    help,
    record,
    invalid,
    feedback,
    wait,
    form,
    familiarisation: h("section", {
      class: "card",
      id: "familiarisation",
      "aria-label": "Familiarisation",
      hidden: true,
    }),
    chart: h("section", { class: "card", id: "histogram", "aria-label": "This block's landing distances" }),
    belief: h("section", { class: "card", id: "belief", "aria-label": "What the planner believes", hidden: true }),
    entries: h("section", { class: "card", id: "entries", "aria-label": "Last entries" }),
    questionnaire: h("section", {
      class: "card",
      id: "questionnaire-step",
      "aria-label": "Questionnaire",
      hidden: true,
    }),
    controls: h("section", { class: "card row", id: "controls", "aria-label": "Session controls" }),
    unsent: h("p", { class: "notice notice-warn", id: "unsent", hidden: true, role: "status" }),
    notStored: h("section", { class: "card notice-warn", id: "not-stored", "aria-label": "Not stored", hidden: true }),
    dialog: h("dialog", { id: "void-dialog", "aria-labelledby": "dialog-title" }),
    announce: h("dialog", {
      id: "step-announcement",
      class: "announce",
      role: "alertdialog",
      "aria-labelledby": "announce-title",
      "aria-describedby": "announce-tell",
    }),
  };
}

function layout(view: HTMLElement, page: Page, code: string): void {
  const el = page.el;
  replace(
    view,
    h("h1", { class: "visually-hidden" }, `Session of ${code}`),
    h(
      "p",
      { class: "crumbs" },
      h("a", { href: "#/studies" }, "Studies"),
      " / ",
      h("a", { href: `#/studies/${page.study.id}` }, `Study ${page.study.id}`),
      " / ",
      code,
    ),
    el.progress,
    h(
      "div",
      { class: "session-grid" },
      h(
        "div",
        { class: "col-main" },
        el.instruction,
        robotCard(page),
        el.unsent,
        el.notStored,
        el.form,
        el.questionnaire,
        el.entries,
      ),
      h("div", { class: "col-side" }, el.familiarisation, el.chart, el.belief, el.controls),
    ),
    el.dialog,
    el.announce,
  );
}

function load(page: Page): Promise<void> {
  const id = page.participantId;
  page.loading ??= Promise.all([api.session(id), api.participant(id), api.demonstrations(id), api.refusedEntries(id)])
    .then(([session, participant, demonstrations, refused]) => {
      const before = page.state?.session ?? null;
      page.state = { session, participant, demonstrations, refused, fetchedAt: performance.now() };
      const change = stepChange(before, session);
      // A message belongs to its step, and a failed refresh to the time before this one.
      if (change !== null || page.el.feedback.textContent?.startsWith(REFRESH_FAILED))
        page.el.feedback.textContent = "";
      render(page);
      if (change !== null) announceChange(page, change);
      retryWhileSolving(page, session.next, page.load);
      // The planner is ready: the block takes throws from now on.
      if (plannerWait(before?.next) !== null && plannerWait(session.next) === null) focusEntry(page);
    })
    .catch((e: unknown) => {
      if (page.state === null) throw e;
      page.el.feedback.textContent = `${REFRESH_FAILED}${errorText(e)}`;
    })
    .finally(() => {
      page.loading = null;
    });
  return page.loading;
}

/**
 * Announce ``change``; once the experimenter acknowledges it, a briefing it showed is recorded
 * (an announcement replaced by a newer one was not acknowledged, so it records nothing).
 */
function announceChange(page: Page, change: StepChange): void {
  const dialog = page.el.announce;
  if (dialog.open) {
    dialog.dataset.superseded = "true";
    dialog.close();
  }
  announce(page, change, () => {
    const superseded = dialog.dataset.superseded === "true";
    delete dialog.dataset.superseded;
    if (superseded) return;
    const next = change.next;
    if (next !== null && briefingFor(page, next) !== null) {
      api.recordBriefing(page.participantId, next.index).catch((e: unknown) => {
        page.el.feedback.textContent = `The briefing was not recorded: ${errorText(e)}`;
      });
    }
    validate(page);
    focusEntry(page);
  });
}

/** On opening the page on a block with a briefing and no throw yet: show it unless recorded. */
async function offerBriefing(page: Page): Promise<void> {
  const session = page.state?.session;
  const step = session?.current_step ?? null;
  if (session?.state !== "block" || step === null || step.attempts > 0 || briefingFor(page, step) === null) return;
  const shown = await api.briefings(page.participantId).catch(() => null);
  if (shown === null || shown.some((b) => b.step_index === step.index) || page.el.announce.open) return;
  announceChange(page, { finished: null, next: step });
}

function render(page: Page): void {
  const state = page.state;
  if (state === null) return;
  renderProgress(page, state);
  renderInstruction(page, state);
  renderFamiliarisation(page, state);
  renderChart(page, state);
  renderBelief(page, state);
  renderEntries(page, state);
  renderQuestionnaire(page, state);
  renderControls(page, state);
  renderUnsent(page);
  renderNotStored(page, state);
  page.el.form.hidden = !accepting(page);
  renderRobot(page);
  renderWait(page);
  // A re-render may remove the element that had focus (Resume becomes Pause): give it back.
  const focused = document.activeElement;
  if (focused === null || focused === document.body || !focused.isConnected) focusEntry(page);
}

/** Put the focus in the entry field when the session takes a throw and no dialog shows. */
function focusEntry(page: Page): void {
  if (open(page) && !page.el.dialog.open && !page.el.announce.open) page.el.input.focus();
}

/** Stop taking throws while the queued ones leave the next one unknown, while the active
 * block waits for its planner, or while the robot has not reached the instruction's position,
 * and say why. */
function renderWait(page: Page): void {
  const planner = plannerWait(page.state?.session.next);
  const reason = accepting(page) ? (waitReason(page) ?? planner ?? robotWait(page)) : null;
  page.el.wait.hidden = reason === null;
  page.el.wait.textContent = reason ?? "";
  page.el.invalid.disabled = !accepting(page) || reason !== null;
  // Nothing is typed before the block has an instruction to type it under.
  page.el.input.disabled = planner !== null;
  if (page.el.lateralInput !== null) page.el.lateralInput.disabled = planner !== null;
  validate(page);
}

/** Whether the form takes a throw now: the session accepts one, none waits in its way and
 * the robot (if one is attached) stands at the instruction or was moved there by hand. */
function open(page: Page): boolean {
  return (
    accepting(page) &&
    waitReason(page) === null &&
    plannerWait(page.state?.session.next) === null &&
    robotWait(page) === null
  );
}

/** Whether a throw recorded now is kept under Not stored (typed while the robot's next
 * position is unknown) instead of being sent. */
function refusing(page: Page): boolean {
  return accepting(page) && positionUnknown(page);
}

/** What a throw is typed under: the instruction on screen and where the robot stands. */
function typedUnder(page: Page, state: State, distance: number | null): Typed {
  const next = state.session.next;
  const instruction: ShownInstruction = {
    state: state.session.state,
    step_index: next.step_index,
    task: next.task,
    condition: next.condition,
    demonstration_number: next.demonstration_number,
    demonstrations_needed: next.demonstrations_needed,
    target_interval: next.target_interval,
    base_position_m: next.base_position_m,
    ...(page.lateral === null
      ? {}
      : { target_cell: next.target_cell ?? null, base_position_y_m: next.base_position_y_m ?? null }),
  };
  const { low, high, tolerance } = page.limits;
  const valid = distance !== null && distance >= low - tolerance && distance <= high + tolerance;
  const robotPosition = next.base_position_m ?? state.session.robot_base_position_m;
  if (page.lateral === null) return { instruction, robotPosition, valid };
  return {
    instruction,
    robotPosition,
    robotPositionY: next.base_position_y_m ?? state.session.robot_base_position_y_m ?? null,
    valid,
  };
}

/** Show a check's message under its field (its help when there is nothing to say). */
function show(input: HTMLInputElement, help: HTMLParagraphElement, check: Check, text: string): void {
  const warning = check.kind === "ok" ? check.warning : null;
  input.setAttribute("aria-invalid", String(check.kind === "error"));
  help.className = check.kind === "error" ? "help error" : warning ? "help warn" : "help";
  help.textContent = check.kind === "error" ? check.message : warning ? warning : text;
}

/** Check the typed distance (and lateral offset), and say what is wrong under each input. */
function validate(page: Page): { distance: Check; lateral: Check | null } {
  const { input, help, record, lateralInput, lateralHelp: sideHelp } = page.el;
  const distance = checkDistance(input.value, page.limits);
  show(input, help, distance, helpText(page.limits));
  let lateral: Check | null = null;
  if (page.lateral !== null && lateralInput !== null && sideHelp !== null) {
    lateral = checkLateral(lateralInput.value, page.lateral.limits);
    show(lateralInput, sideHelp, lateral, lateralHelp(page.lateral.limits));
  }
  record.disabled =
    distance.kind !== "ok" || (lateral !== null && lateral.kind !== "ok") || !(open(page) || refusing(page));
  return { distance, lateral };
}

/**
 * The session's version a throw's answer gave: what a step or a correction clicked right after
 * "Recorded" acts on, before the page's reload lands (else it would be refused as stale).
 */
function actOnVersion(page: Page, answered: number): void {
  const session = page.state?.session;
  if (session !== undefined && answered > session.version) session.version = answered;
}

/** Queue a throw, send the queue, and tell what became of it. */
async function send(page: Page, state: State, distance: number | null, lateral: number | null = null): Promise<void> {
  const { input, feedback, lateralInput } = page.el;
  const typed = { ...typedUnder(page, state, distance), movedByHand: takeMovedByHand(page) };
  enqueue(page.participantId, distance, state.session.version, typed, page.lateral === null ? undefined : lateral);
  input.value = "";
  if (lateralInput !== null) lateralInput.value = "";
  validate(page);
  feedback.textContent = `Sending ${distance === null ? "an invalid throw" : metres(distance, 3)}…`;
  const result = await flush();
  const parts: string[] = [];
  const last = result.sent.at(-1);
  if (last) {
    actOnVersion(page, last.version);
    const d = last.demonstration;
    const side =
      d.lateral_offset_m === null || d.lateral_offset_m === undefined
        ? ""
        : `, ${metres(d.lateral_offset_m, 3)} lateral`;
    parts.push(
      `Recorded ${d.landing_distance_m === null ? "invalid throw" : metres(d.landing_distance_m, 3)}${side}${d.valid ? "" : " (invalid)"}.`,
    );
  }
  for (const r of result.rejected)
    parts.push(
      `Not stored: ${r.entry.landing_distance_m ?? "invalid throw"} — ${errorText(r.error)} (kept under "Not stored").`,
    );
  if (result.waiting > 0) parts.push("Not yet sent: kept on this device, retrying.");
  feedback.textContent = parts.join(" ");
  await page.load();
  focusEntry(page);
}

/** Keep a throw typed while the robot's next position is unknown under Not stored. */
function keep(page: Page, state: State, distance: number, lateral: number | null): void {
  const { input, feedback, lateralInput } = page.el;
  const typed = typedUnder(page, state, distance);
  refuseHere(
    page.participantId,
    distance,
    state.session.version,
    typed,
    POSITION_UNKNOWN,
    page.lateral === null ? undefined : lateral,
  );
  input.value = "";
  if (lateralInput !== null) lateralInput.value = "";
  validate(page);
  feedback.textContent = `Not stored: ${metres(distance, 3)} — ${POSITION_UNKNOWN} (kept under "Not stored").`;
}

function wireEntry(page: Page): void {
  const { form, input, help, invalid } = page.el;
  const side = page.el.lateralInput;
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const { distance, lateral } = validate(page);
    if (distance.kind === "empty") help.textContent = "Type the landing distance first";
    else if (distance.kind === "ok" && (lateral === null || lateral.kind === "ok") && page.state !== null) {
      const offset = lateral?.kind === "ok" ? lateral.value : null;
      if (open(page)) void send(page, page.state, distance.value, offset);
      else if (refusing(page)) keep(page, page.state, distance.value, offset);
    }
  });
  input.addEventListener("input", () => validate(page));
  // Over two features Enter in the distance moves on to the lateral offset (the record button
  // is disabled until both are typed, so the form itself would not take the Enter).
  input.addEventListener("keydown", (event) => {
    if (event.key !== "Enter" || side === null) return;
    const { distance, lateral } = validate(page);
    if (distance.kind === "ok" && lateral?.kind !== "ok") {
      event.preventDefault();
      side.focus();
    }
  });
  side?.addEventListener("input", () => validate(page));
  page.el.dialog.addEventListener("close", () => focusEntry(page));
  invalid.addEventListener("click", () => {
    if (page.state !== null && open(page)) void send(page, page.state, null);
  });
}

/** The server is the truth: refresh on focus, when the queue changes and every few seconds. */
function watch(page: Page): () => void {
  const poll = window.setInterval(() => {
    if (document.visibilityState === "visible" && !page.el.dialog.open) void page.load();
  }, 4000);
  const onFocus = (): void => void page.load();
  window.addEventListener("focus", onFocus);
  const unsubscribe = onQueueChange(() => {
    renderUnsent(page);
    renderWait(page);
    if (page.state !== null) renderNotStored(page, page.state);
    if (unsentCount(page) === 0) void page.load();
  });
  return () => {
    window.clearInterval(poll);
    window.clearInterval(page.timer);
    stopRetrying(page);
    window.removeEventListener("focus", onFocus);
    unsubscribe();
  };
}

export async function renderSession(view: HTMLElement, participantId: number): Promise<() => void> {
  const participant = await api.participant(participantId);
  const study = await api.study(participant.study_id);
  const feature = study.protocol.feature;
  const limits: Limits = {
    low: feature.low,
    high: feature.high,
    tolerance: feature.tolerance ?? 0,
    plausibleMax: feature.plausible_max,
  };
  const n = Math.round((feature.high - feature.low) / feature.interval);
  const edges = Array.from({ length: n + 1 }, (_, i) => feature.low + i * feature.interval);
  const side = lateralLimits(study);
  const lateral =
    side === null || !study.protocol.lateral
      ? null
      : { limits: side, n: Math.round((side.high - side.low) / study.protocol.lateral.interval) };
  const page: Page = {
    participantId,
    study,
    limits,
    n,
    edges,
    lateral,
    el: skeleton(limits, side),
    state: null,
    loading: null,
    timer: undefined,
    qrFor: null,
    load: () => load(page),
  };
  layout(view, page, participant.code);
  wireEntry(page);
  wireRobot(page);
  await page.load();
  focusEntry(page);
  await offerBriefing(page);
  return watch(page);
}
