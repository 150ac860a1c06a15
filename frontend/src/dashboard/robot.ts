// The station's robot on the run-a-session page: what it is doing, the entry's wait for it to
// arrive at the instruction's position (or for the experimenter's "moved by hand", which goes
// with the next throw rather than as a write of its own), and the kinesthetic recording's
// record and stop. Without a robot attached (the session's `robot` is null) none of it shows
// and the entry never waits for it; the card then only offers to attach one by its address
// (the station's one robot, which Detach releases).
//
// Shortcuts are single letters, which the distance field never takes (it holds digits, a
// comma or a period), so they work while it has the focus: H moved by hand, R record, S stop.
// They are not listened for in the address field, which takes letters.

import { ApiError, api, type RobotStatus, type StationRobot } from "../api";
import { h, metres, replace } from "../dom";
import { accepting, errorText, type Page } from "./session-page";

interface AttachUi {
  form: HTMLFormElement;
  input: HTMLInputElement;
  detach: HTMLButtonElement;
  error: HTMLElement;
  note: HTMLElement;
  /** Whether the last session showed a robot: when that changes, the address is asked again. */
  present: boolean | undefined;
}

interface RobotUi {
  card: HTMLElement;
  /** The robot's state and the recording: rebuilt at each render. */
  status: HTMLElement;
  /** The address field: built once, so a render never takes what is being typed. */
  attach: AttachUi;
  /** The experimenter said the robot was moved by hand: sent with the next throw. */
  manual: boolean;
  /** A quicker refresh while the entry waits for the robot. */
  timer: number | undefined;
  busy: boolean;
}

const FAST_REFRESH_MS = 500;
const KEYS = { manual: "h", record: "r", stop: "s" } as const;
const uis = new WeakMap<Page, RobotUi>();

function ui(page: Page): RobotUi {
  let found = uis.get(page);
  if (found === undefined) {
    const status = h("div", { id: "robot-status" });
    const attach = attachForm(page);
    const card = h(
      "section",
      { class: "card", id: "robot", "aria-labelledby": "robot-title" },
      h("h2", { id: "robot-title" }, "Robot"),
      status,
      attach.form,
    );
    found = { card, status, attach, manual: false, timer: undefined, busy: false };
    uis.set(page, found);
  }
  return found;
}

function attachForm(page: Page): AttachUi {
  const error = h("p", { class: "error", id: "robot-url-error", "aria-live": "polite" });
  const note = h("p", { id: "robot-attached", role: "status" });
  const input = h("input", {
    id: "robot-url",
    name: "url",
    type: "text",
    inputmode: "url",
    autocomplete: "off",
    spellcheck: "false",
    placeholder: "tcp://HOST:9559",
    "aria-describedby": "robot-url-help robot-url-error",
  });
  const detach = h(
    "button",
    { type: "button", id: "detach-robot", onclick: () => void attachRobot(page, null) },
    "Detach",
  );
  const form = h(
    "form",
    { id: "robot-attach", novalidate: true, "aria-label": "The station's robot" },
    h(
      "div",
      { class: "field" },
      h("label", { for: "robot-url" }, "Robot address"),
      input,
      h(
        "p",
        { class: "help", id: "robot-url-help" },
        "tcp://HOST:9559 (NAOqi 2.5) or tcps://HOST:9503 (NAOqi 2.9; its account is the server's settings)",
      ),
    ),
    h("div", { class: "row" }, h("button", { type: "submit", id: "attach-robot" }, "Attach"), detach),
    error,
    note,
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    void attachRobot(page, input.value.trim());
  });
  return { form, input, detach, error, note, present: undefined };
}

/** Show the station's robot in the address field (unless it is being edited). */
function showAttached(page: Page): (robot: StationRobot) => void {
  return (robot) => {
    const attach = ui(page).attach;
    if (document.activeElement !== attach.input && robot.url !== null) attach.input.value = robot.url;
    attach.note.textContent = robot.url === null ? "No robot is attached to this station." : `Attached: ${robot.url}.`;
  };
}

/** Attach the robot at ``url`` (null: detach the station's robot), then reload the session. */
async function attachRobot(page: Page, url: string | null): Promise<void> {
  const attach = ui(page).attach;
  attach.error.textContent = "";
  attach.input.removeAttribute("aria-invalid");
  try {
    showAttached(page)(url === null ? await api.detachRobot() : await api.attachRobot(url));
  } catch (e: unknown) {
    const field = e instanceof ApiError ? e.errors.find((error) => error.field === "url") : undefined;
    if (field !== undefined) attach.input.setAttribute("aria-invalid", "true");
    attach.error.textContent = `${url === null ? "Not detached" : "Not attached"}: ${field?.message ?? errorText(e)}`;
    if (field !== undefined) attach.input.focus();
  }
  await page.load();
}

function robotOf(page: Page): RobotStatus | null {
  return page.state?.session.robot ?? null;
}

/** The robot's card, filled by {@link renderRobot}; placed once by the page's layout. */
export function robotCard(page: Page): HTMLElement {
  return ui(page).card;
}

/** Why the entry waits for the robot, or null: it stands at the instruction, the experimenter
 * moved it by hand, no robot is attached or the session takes no throw. */
export function robotWait(page: Page): string | null {
  const robot = robotOf(page);
  if (robot === null || !accepting(page) || robot.state === "arrived" || ui(page).manual) return null;
  const goal = goalOf(page);
  const byHand = `or move it there by hand and press "Moved by hand" (${KEYS.manual.toUpperCase()})`;
  if (robot.state === "moving") return `Waiting for the robot to arrive at ${goal}, ${byHand}.`;
  if (robot.state === "unavailable")
    return `The robot is unavailable: move it to ${goal} by hand and press "Moved by hand" (${KEYS.manual.toUpperCase()}).`;
  const why = robot.problem ? `: ${robot.problem}` : "";
  return `The robot is not at ${goal}${why}; wait, ${byHand}.`;
}

/** Whether the next throw goes with "moved by hand"; asking clears it (it is the next one's). */
export function takeMovedByHand(page: Page): boolean {
  const state = ui(page);
  const manual = state.manual && robotOf(page) !== null;
  state.manual = false;
  return manual;
}

/** A base position: x, and y when the protocol moves the robot sideways too. */
function where(x: number | null | undefined, y: number | null | undefined): string {
  return y === null || y === undefined ? metres(x) : `${metres(x)}, ${metres(y)} to the side`;
}

/** The instruction's base position (over two features, both coordinates). */
function goalOf(page: Page): string {
  const next = page.state?.session.next;
  return where(next?.base_position_m, next?.base_position_y_m);
}

function stateText(robot: RobotStatus, goal: string): string {
  const here = where(robot.base_position_m, robot.base_position_y_m);
  switch (robot.state) {
    case "arrived":
      return `Arrived at ${here}.`;
    case "moving":
      return `Moving to ${goal} (now at ${here}).`;
    case "unavailable":
      return "Unavailable: the server reconnects by itself.";
    default:
      return robot.problem ? `Stopped at ${here}: ${robot.problem}` : `Connected, at ${here}.`;
  }
}

function recordingText(robot: RobotStatus): string {
  if (robot.recording === "recording")
    return `Recording: guide the arm through the throw, then Stop (${KEYS.stop.toUpperCase()}).`;
  if (robot.recording === "recorded") return "Recorded: stored with the next throw.";
  if (robot.recording === "lost")
    return "A recording was lost with the robot's connection: the throw after it is stored without a trajectory (record again once the robot is back).";
  return "";
}

function button(
  id: string,
  label: string,
  key: string,
  onClick: () => void,
  disabled: boolean,
  pressed?: boolean,
): HTMLButtonElement {
  const attrs = {
    type: "button",
    id,
    "aria-keyshortcuts": key.toUpperCase(),
    disabled,
    "aria-pressed": pressed === undefined ? null : String(pressed),
  };
  return h("button", { ...attrs, onclick: () => onClick() }, `${label} `, h("kbd", {}, key.toUpperCase()));
}

/** Fill the robot's card from the last load, and refresh quickly while the entry waits. */
export function renderRobot(page: Page): void {
  const state = ui(page);
  const robot = robotOf(page);
  window.clearTimeout(state.timer);
  state.attach.detach.disabled = robot === null;
  if (state.attach.present !== (robot !== null)) {
    state.attach.present = robot !== null; // attached or detached here or at another station
    void api.stationRobot().then(showAttached(page), () => undefined);
  }
  if (robot === null) {
    state.manual = false;
    replace(state.status);
    return;
  }
  if (robot.state === "arrived") state.manual = false;
  const takes = accepting(page);
  const recording = robot.recording ?? "none";
  const goal = goalOf(page);
  replace(
    state.status,
    h("p", { id: "robot-state", role: "status" }, stateText(robot, goal)),
    h(
      "div",
      { class: "row" },
      button(
        "moved-by-hand",
        "Moved by hand",
        KEYS.manual,
        () => markManual(page),
        !takes || robot.state === "arrived",
        state.manual,
      ),
      button(
        "record-demo",
        "Record",
        KEYS.record,
        () => void order(page, true),
        !takes || state.busy || recording === "recording" || robot.state !== "arrived",
      ),
      button("stop-demo", "Stop", KEYS.stop, () => void order(page, false), state.busy || recording !== "recording"),
    ),
    h("p", { id: "recording-state", role: "status" }, recordingText(robot)),
  );
  if (robotWait(page) !== null || recording === "recording")
    state.timer = window.setTimeout(() => void page.load(), FAST_REFRESH_MS);
}

function markManual(page: Page): void {
  const robot = robotOf(page);
  if (robot === null || !accepting(page) || robot.state === "arrived") return;
  ui(page).manual = true;
  void page.load();
}

async function order(page: Page, on: boolean): Promise<void> {
  const state = ui(page);
  if (state.busy) return;
  state.busy = true;
  try {
    await api.recording(page.participantId, on);
  } catch (e: unknown) {
    page.el.feedback.textContent = `${on ? "Recording did not start" : "Recording did not stop"}: ${errorText(e)}`;
  } finally {
    state.busy = false;
  }
  await page.load();
}

/** The shortcuts, on the entry form and the robot's card (so they die with the page). */
export function wireRobot(page: Page): void {
  const onKey = (event: KeyboardEvent): void => {
    if (event.ctrlKey || event.altKey || event.metaKey || robotOf(page) === null) return;
    const id = { [KEYS.manual]: "moved-by-hand", [KEYS.record]: "record-demo", [KEYS.stop]: "stop-demo" }[
      event.key.toLowerCase()
    ];
    if (id === undefined) return;
    event.preventDefault(); // a letter the distance field would not take anyway
    const target = ui(page).card.querySelector<HTMLButtonElement>(`#${id}`);
    if (target !== null && !target.disabled) target.click();
  };
  page.el.form.addEventListener("keydown", onKey);
  ui(page).status.addEventListener("keydown", onKey);
}
