// Landing-distance validation as the experimenter types (the server checks again).

export interface Limits {
  low: number;
  high: number;
  tolerance: number;
  plausibleMax: number;
}

export type Check =
  | { kind: "empty" }
  | { kind: "error"; message: string }
  | { kind: "ok"; value: number; warning: string | null };

const NUMBER = /^[+-]?(\d+([.,]\d*)?|[.,]\d+)$/;

export function checkDistance(text: string, limits: Limits): Check {
  const trimmed = text.trim();
  if (trimmed === "") return { kind: "empty" };
  if (!NUMBER.test(trimmed)) return { kind: "error", message: "Not a number: type the distance in metres, e.g. 0.85" };
  const value = Number(trimmed.replace(",", "."));
  if (!Number.isFinite(value)) return { kind: "error", message: "Not a number: type the distance in metres, e.g. 0.85" };
  if (value < 0) return { kind: "error", message: "A landing distance cannot be negative" };
  if (value > limits.plausibleMax) {
    return {
      kind: "error",
      message: `Too far: more than ${limits.plausibleMax} m is not a plausible throw (metres, not centimetres?)`,
    };
  }
  const inside = value >= limits.low - limits.tolerance && value <= limits.high + limits.tolerance;
  const warning = inside
    ? null
    : `Outside the valid area (${limits.low.toFixed(2)}–${limits.high.toFixed(2)} m): stored as an invalid throw`;
  return { kind: "ok", value: Math.round(value * 1000) / 1000, warning };
}
