// The checks of typed numbers: the landing distance (src/validate.ts) and, over two features,
// the lateral offset (src/dashboard/lateral.ts), as the experimenter types them.

import { describe, expect, it } from "vitest";
import { checkLateral } from "../src/dashboard/lateral";
import { appliedRange, checkDistance, type Limits } from "../src/validate";

const distance: Limits = { low: 0.5, high: 2.5, tolerance: 0.05, plausibleMax: 10 };
const lateral: Limits = { low: -0.4, high: 0.4, tolerance: 0.02, plausibleMax: 3 };

const NOT_A_DISTANCE = "Not a number: type the distance in metres, e.g. 0.85";
const NOT_AN_OFFSET = "Not a number: type the offset in metres, e.g. -0.12";

describe("checkDistance", () => {
  it.each(["", "   ", "\t"])("leaves an empty field (%j) unchecked", (text) => {
    expect(checkDistance(text, distance)).toEqual({ kind: "empty" });
  });

  it.each([
    ["1.25", 1.25],
    [" 1.25 ", 1.25],
    ["1,25", 1.25],
    ["+1.5", 1.5],
    [".75", 0.75],
    [",75", 0.75],
    ["2.", 2],
    ["2", 2],
    ["1.23449", 1.234],
    ["1.2345", 1.235],
  ])("reads %j as %d metres (to the millimetre)", (text, value) => {
    expect(checkDistance(text, distance)).toEqual({ kind: "ok", value, warning: null });
  });

  it.each(["abc", "1.2.3", "1,2,3", "1e2", "0x1", "1 2", ".", "-", "1.2m", "Infinity", "NaN", "١٫٢"])(
    "refuses %j as not a number",
    (text) => {
      expect(checkDistance(text, distance)).toEqual({ kind: "error", message: NOT_A_DISTANCE });
    },
  );

  it("refuses a negative distance", () => {
    expect(checkDistance("-0.3", distance)).toEqual({
      kind: "error",
      message: "A landing distance cannot be negative",
    });
  });

  it("refuses a distance past the plausible maximum, and takes the maximum itself", () => {
    expect(checkDistance("10.001", distance)).toEqual({
      kind: "error",
      message: "Too far: more than 10 m is not a plausible throw (metres, not centimetres?)",
    });
    expect(checkDistance("10", distance)).toMatchObject({ kind: "ok", value: 10 });
  });

  it("takes a distance within the tolerance as valid, with a warning", () => {
    const band =
      "Within the 0.05 m tolerance of the valid area (0.50–2.50 m): stored as valid, in the nearest interval";
    expect(checkDistance("0.46", distance)).toEqual({ kind: "ok", value: 0.46, warning: band });
    expect(checkDistance("2.55", distance)).toEqual({ kind: "ok", value: 2.55, warning: band });
    expect(checkDistance("0.5", distance)).toEqual({ kind: "ok", value: 0.5, warning: null });
    expect(checkDistance("2.5", distance)).toEqual({ kind: "ok", value: 2.5, warning: null });
  });

  it("takes a distance outside the valid area, to be stored as an invalid throw", () => {
    const outside = "Outside the valid area (0.450–2.550 m): stored as an invalid throw";
    expect(checkDistance("0.449", distance)).toEqual({ kind: "ok", value: 0.449, warning: outside });
    expect(checkDistance("2.551", distance)).toEqual({ kind: "ok", value: 2.551, warning: outside });
    expect(checkDistance("0", distance)).toEqual({ kind: "ok", value: 0, warning: outside });
  });
});

describe("appliedRange", () => {
  it("widens the valid area by its tolerance, to the millimetre when there is one", () => {
    expect(appliedRange(distance)).toBe("0.450–2.550 m");
    expect(appliedRange({ ...distance, tolerance: 0 })).toBe("0.50–2.50 m");
  });
});

describe("checkLateral", () => {
  it.each(["", "  "])("leaves an empty field (%j) unchecked", (text) => {
    expect(checkLateral(text, lateral)).toEqual({ kind: "empty" });
  });

  it.each([
    ["-0.12", -0.12],
    ["-0,12", -0.12],
    ["+0.3", 0.3],
    ["0", 0],
    ["-.25", -0.25],
    [" 0.1234 ", 0.123],
    ["0.42", 0.42],
    ["-0.42", -0.42],
  ])("reads %j as %d metres, inside the valid range or its tolerance", (text, value) => {
    expect(checkLateral(text, lateral)).toEqual({ kind: "ok", value, warning: null });
  });

  it.each(["left", "1e-1", "--0.1", "0.1.2", "+-1", "Infinity"])("refuses %j as not a number", (text) => {
    expect(checkLateral(text, lateral)).toEqual({ kind: "error", message: NOT_AN_OFFSET });
  });

  it("takes an offset outside the valid range, to be stored as an invalid throw", () => {
    const warning = "Outside the valid lateral range: stored as an invalid throw";
    expect(checkLateral("0.421", lateral)).toEqual({ kind: "ok", value: 0.421, warning });
    expect(checkLateral("-2.5", lateral)).toEqual({ kind: "ok", value: -2.5, warning });
  });

  it("refuses an offset past the plausible maximum on either side", () => {
    const message = "More than 3 m to the side is not a plausible throw";
    expect(checkLateral("3.01", lateral)).toEqual({ kind: "error", message });
    expect(checkLateral("-3.01", lateral)).toEqual({ kind: "error", message });
    expect(checkLateral("-3", lateral)).toMatchObject({ kind: "ok", value: -3 });
  });
});
