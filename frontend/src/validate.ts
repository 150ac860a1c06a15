// Landing-distance validation as the experimenter types (the server checks again).

export interface Limits {
  low: number;
  high: number;
  tolerance: number;
  plausibleMax: number;
}

export type Check =
  { kind: "empty" } | { kind: "error"; message: string } | { kind: "ok"; value: number; warning: string | null };

const NUMBER = /^[+-]?(\d+([.,]\d*)?|[.,]\d+)$/;

/** The range a throw is counted valid in: the valid area widened by its tolerance. */
export function appliedRange(limits: Limits): string {
  const digits = limits.tolerance > 0 ? 3 : 2;
  return `${(limits.low - limits.tolerance).toFixed(digits)}–${(limits.high + limits.tolerance).toFixed(digits)} m`;
}

export function checkDistance(text: string, limits: Limits): Check {
  const trimmed = text.trim();
  if (trimmed === "") return { kind: "empty" };
  if (!NUMBER.test(trimmed)) return { kind: "error", message: "Not a number: type the distance in metres, e.g. 0.85" };
  const value = Number(trimmed.replace(",", "."));
  if (!Number.isFinite(value))
    return { kind: "error", message: "Not a number: type the distance in metres, e.g. 0.85" };
  if (value < 0) return { kind: "error", message: "A landing distance cannot be negative" };
  if (value > limits.plausibleMax) {
    return {
      kind: "error",
      message: `Too far: more than ${limits.plausibleMax} m is not a plausible throw (metres, not centimetres?)`,
    };
  }
  const inside = value >= limits.low - limits.tolerance && value <= limits.high + limits.tolerance;
  const band = inside && (value < limits.low || value > limits.high);
  const warning = inside
    ? band
      ? `Within the ${limits.tolerance} m tolerance of the valid area (${limits.low.toFixed(2)}–${limits.high.toFixed(2)} m): stored as valid, in the nearest interval`
      : null
    : `Outside the valid area (${appliedRange(limits)}): stored as an invalid throw`;
  return { kind: "ok", value: Math.round(value * 1000) / 1000, warning };
}
