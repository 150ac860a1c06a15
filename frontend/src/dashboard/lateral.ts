// A protocol over two features on the run-a-session page: the second field of the throw's form
// (the lateral offset, + to the robot's left), its check as it is typed, the robot's sideways
// position in the instruction, and the block's heat map over the cells with their targets.

import type { Study } from "../api";
import { h, metres } from "../dom";
import { heatmap } from "../heatmap";
import type { Check, Limits } from "../validate";
import type { Page, State } from "./session-page";

const NUMBER = /^[+-]?(\d+([.,]\d*)?|[.,]\d+)$/;

/** The lateral feature's limits, or null for a protocol over one feature. */
export function lateralLimits(study: Study): Limits | null {
  const lateral = study.protocol.lateral;
  if (lateral === null || lateral === undefined) return null;
  return {
    low: lateral.low,
    high: lateral.high,
    tolerance: lateral.tolerance ?? 0,
    plausibleMax: lateral.plausible_max,
  };
}

export function lateralHelp(limits: Limits): string {
  const t = limits.tolerance;
  return `Metres from the throw line, + to the robot's left; valid ${(limits.low - t).toFixed(3)} to ${(limits.high + t).toFixed(3)} m.`;
}

/** The second field of the form: its label, input and help. */
export function lateralField(limits: Limits): {
  label: HTMLElement;
  input: HTMLInputElement;
  help: HTMLParagraphElement;
} {
  const input = h("input", {
    id: "lateral",
    name: "lateral",
    inputmode: "decimal",
    autocomplete: "off",
    "aria-describedby": "lateral-help",
    "aria-invalid": "false",
  });
  const label = h("label", { for: "lateral", class: "big-label" }, "Lateral offset (m, + = robot's left)");
  const help = h("p", { id: "lateral-help", class: "help" }, lateralHelp(limits));
  return { label, input, help };
}

/** Check a typed lateral offset (signed metres), as the server will. */
export function checkLateral(text: string, limits: Limits): Check {
  const trimmed = text.trim();
  if (trimmed === "") return { kind: "empty" };
  const value = Number(trimmed.replace(",", "."));
  if (!NUMBER.test(trimmed) || !Number.isFinite(value))
    return { kind: "error", message: "Not a number: type the offset in metres, e.g. -0.12" };
  if (Math.abs(value) > limits.plausibleMax)
    return { kind: "error", message: `More than ${limits.plausibleMax} m to the side is not a plausible throw` };
  const inside = value >= limits.low - limits.tolerance && value <= limits.high + limits.tolerance;
  return {
    kind: "ok",
    value: Math.round(value * 1000) / 1000,
    warning: inside ? null : "Outside the valid lateral range: stored as an invalid throw",
  };
}

/** Where the robot stands sideways, for the instruction (null over one feature). */
export function sidewaysLine(s: State): HTMLElement | null {
  const next = s.session.next;
  if (next.base_position_y_m === null || next.base_position_y_m === undefined) return null;
  const side = (v: number): string =>
    Math.abs(v) < 0.0005 ? "on the throw line" : `${metres(Math.abs(v))} to its ${v > 0 ? "left" : "right"}`;
  const move = next.base_offset_y_m ?? 0;
  const step =
    Math.abs(move) < 0.0005
      ? "stays sideways"
      : `moves ${metres(Math.abs(move))} to its ${move > 0 ? "left" : "right"}`;
  const cell = next.target_cell;
  const lat = next.target_lateral_m;
  return h(
    "p",
    { class: "where", id: "sideways" },
    `Sideways the robot ${step}: base y ${metres(next.base_position_y_m)}; the target area ${side(next.robot_to_target_y_m ?? 0)}.`,
    cell && lat
      ? ` Cell asked for: ${cell[0] + 1},${cell[1] + 1} (lateral ${lat[0].toFixed(2)} to ${lat[1].toFixed(2)} m).`
      : "",
  );
}

function edges(low: number, high: number, interval: number): number[] {
  const n = Math.round((high - low) / interval);
  return Array.from({ length: n + 1 }, (_, i) => low + i * interval);
}

/** The block's heat map over the cells, or null over one feature. */
export function cellsChart(page: Page, s: State, target: number[] | null): SVGSVGElement | null {
  const { feature, lateral } = page.study.protocol;
  if (lateral === null || lateral === undefined) return null;
  const step = s.session.current_step;
  const lateralEdges = edges(lateral.low, lateral.high, lateral.interval);
  const cells = page.n * (lateralEdges.length - 1);
  const counts = Array.from({ length: cells }, () => 0);
  let outside = 0;
  for (const d of s.demonstrations) {
    if (step === null || d.step_index !== step.index || d.voided_at !== null) continue;
    if (d.valid && d.interval !== null && d.interval < cells) counts[d.interval] = (counts[d.interval] ?? 0) + 1;
    else outside += 1;
  }
  const distanceEdges = edges(feature.low, feature.high, feature.interval);
  return heatmap({ distanceEdges, lateralEdges, counts, target, outside, highlight: s.session.next.target_interval });
}
