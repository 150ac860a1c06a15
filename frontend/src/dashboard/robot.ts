// The station's robot on the run-a-session page: what it is doing, the entry's wait for it to
// arrive at the instruction's position (or for the experimenter's "moved by hand", which goes
// with the next throw rather than as a write of its own), and the kinesthetic recording's
// record and stop. Without a robot attached (the session's `robot` is null) none of it shows
// and the entry never waits for it.
//
// Shortcuts are single letters, which the distance field never takes (it holds digits, a
// comma or a period), so they work while it has the focus: H moved by hand, R record, S stop.

import { api, type RobotStatus } from "../api";
import { h, metres, replace } from "../dom";
import { accepting, errorText, type Page } from "./session-page";

interface RobotUi {
  card: HTMLElement;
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
    const card = h("section", { class: "card", id: "robot", "aria-label": "Robot", hidden: true });
    found = { card, manual: false, timer: undefined, busy: false };
    uis.set(page, found);
  }
  return found;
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
  const goal = metres(page.state?.session.next.base_position_m ?? null);
  const byHand = `or move it there by hand and press "Moved by hand" (${KEYS.manual.toUpperCase()})`;
  if (robot.state === "moving") return `Waiting for the robot to arrive at ${goal}, ${byHand}.`;
  if (robot.state === "unavailable") return `The robot is unavailable: move it to ${goal} by hand and press "Moved by hand" (${KEYS.manual.toUpperCase()}).`;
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

function stateText(robot: RobotStatus, goal: number | null | undefined): string {
  const here = metres(robot.base_position_m);
  switch (robot.state) {
    case "arrived":
      return `Arrived at ${here}.`;
    case "moving":
      return `Moving to ${metres(goal)} (now at ${here}).`;
    case "unavailable":
      return "Unavailable: the server reconnects by itself.";
    default:
      return robot.problem ? `Stopped at ${here}: ${robot.problem}` : `Connected, at ${here}.`;
  }
}

function recordingText(robot: RobotStatus): string {
  if (robot.recording === "recording") return `Recording: guide the arm through the throw, then Stop (${KEYS.stop.toUpperCase()}).`;
  if (robot.recording === "recorded") return "Recorded: stored with the next throw.";
  return "";
}

function button(id: string, label: string, key: string, onClick: () => void, disabled: boolean, pressed?: boolean): HTMLButtonElement {
  const attrs = { type: "button", id, "aria-keyshortcuts": key.toUpperCase(), disabled, "aria-pressed": pressed === undefined ? null : String(pressed) };
  return h("button", { ...attrs, onclick: () => onClick() }, `${label} `, h("kbd", {}, key.toUpperCase()));
}

/** Fill the robot's card from the last load, and refresh quickly while the entry waits. */
export function renderRobot(page: Page): void {
  const state = ui(page);
  const robot = robotOf(page);
  state.card.hidden = robot === null;
  window.clearTimeout(state.timer);
  if (robot === null) {
    state.manual = false;
    return;
  }
  if (robot.state === "arrived") state.manual = false;
  const takes = accepting(page);
  const recording = robot.recording ?? "none";
  const goal = page.state?.session.next.base_position_m;
  replace(
    state.card,
    h("h2", {}, "Robot"),
    h("p", { id: "robot-state", role: "status" }, stateText(robot, goal)),
    h(
      "div",
      { class: "row" },
      button("moved-by-hand", "Moved by hand", KEYS.manual, () => markManual(page), !takes || robot.state === "arrived", state.manual),
      button("record-demo", "Record", KEYS.record, () => void order(page, true), !takes || state.busy || recording === "recording" || robot.state !== "arrived"),
      button("stop-demo", "Stop", KEYS.stop, () => void order(page, false), state.busy || recording !== "recording"),
    ),
    h("p", { id: "recording-state", role: "status" }, recordingText(robot)),
  );
  if (robotWait(page) !== null || recording === "recording") state.timer = window.setTimeout(() => void page.load(), FAST_REFRESH_MS);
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
    const id = { [KEYS.manual]: "moved-by-hand", [KEYS.record]: "record-demo", [KEYS.stop]: "stop-demo" }[event.key.toLowerCase()];
    if (id === undefined) return;
    event.preventDefault(); // a letter the distance field would not take anyway
    const target = ui(page).card.querySelector<HTMLButtonElement>(`#${id}`);
    if (target !== null && !target.disabled) target.click();
  };
  page.el.form.addEventListener("keydown", onKey);
  ui(page).card.addEventListener("keydown", onKey);
}
