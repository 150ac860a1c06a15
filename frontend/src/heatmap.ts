// A block's throws over a grid of two features as a heat map: one cell per pair of intervals
// (rows: landing distance, nearest the robot at the bottom; columns: lateral offset, the robot's
// left on the left), each showing its count against its target and shaded by how full it is.
// The shade stops at half opacity so that the counts on it (dark, dark red over target) keep a
// contrast of 4.5:1 or more; its text alternative names every cell by its ranges in metres.

const SVG = "http://www.w3.org/2000/svg";

function el(tag: string, attrs: Record<string, string | number>, text?: string): SVGElement {
  const element = document.createElementNS(SVG, tag);
  for (const [name, value] of Object.entries(attrs)) element.setAttribute(name, String(value));
  if (text !== undefined) element.textContent = text;
  return element;
}

export interface HeatmapData {
  distanceEdges: number[]; // n1 + 1 edges in metres
  lateralEdges: number[]; // n2 + 1 edges in metres (+ = the robot's left)
  counts: number[]; // n1 * n2 counts, row-major (cell = i1 * n2 + i2)
  target: number[] | null; // n1 * n2 target counts, when known
  outside: number; // throws outside either valid range
  highlight: number | null; // the cell the robot asks for
}

interface Grid {
  n1: number;
  n2: number;
  left: number;
  top: number;
  cell: number;
  scale: number;
}

/** Cell (``i1``, ``i2``): its square, shaded by its count against its target, and its label. */
function drawCell(svg: SVGSVGElement, data: HeatmapData, grid: Grid, i1: number, i2: number): void {
  const { n1, n2, left, top, cell, scale } = grid;
  const k = i1 * n2 + i2;
  const count = data.counts[k] ?? 0;
  const target = data.target?.[k];
  // Columns run from the robot's left (+) to its right, as the experimenter faces the throw.
  const x = left + (n2 - 1 - i2) * cell;
  const y = top + (n1 - 1 - i1) * cell;
  const full = target !== undefined && target > 0 ? Math.min(count / target, 1.5) / 1.5 : count / scale;
  const cls = k === data.highlight ? "cell cell-target" : "cell";
  svg.append(
    el("rect", {
      x: x + 2,
      y: y + 2,
      width: cell - 4,
      height: cell - 4,
      class: cls,
      "fill-opacity": (0.1 + 0.4 * full).toFixed(2),
      "data-cell": k,
    }),
  );
  const label = target === undefined ? String(count) : `${count}/${target}`;
  svg.append(
    el(
      "text",
      {
        x: x + cell / 2,
        y: y + cell / 2 + 5,
        "text-anchor": "middle",
        class: count > (target ?? Number.POSITIVE_INFINITY) ? "count over" : "count",
      },
      label,
    ),
  );
}

export function heatmap(data: HeatmapData): SVGSVGElement {
  const n1 = data.distanceEdges.length - 1;
  const n2 = data.lateralEdges.length - 1;
  const width = 480;
  const left = 52;
  const top = 10;
  const cell = Math.min(70, (width - left - 10) / n2);
  const height = top + n1 * cell + 46;
  const svg = document.createElementNS(SVG, "svg") as SVGSVGElement;
  svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
  svg.setAttribute("class", "heatmap");
  svg.setAttribute("role", "img");
  const range = (edges: number[], i: number): string =>
    `${(edges[i] ?? 0).toFixed(2)}–${(edges[i + 1] ?? 0).toFixed(2)} m`;
  const summary = data.counts.map((c, k) => {
    const i1 = Math.floor(k / n2);
    const i2 = k % n2;
    const asked = k === data.highlight ? " (asked for)" : "";
    return `cell ${i1 + 1},${i2 + 1} (distance ${range(data.distanceEdges, i1)}, lateral ${range(data.lateralEdges, i2)})${asked}: ${c}${data.target ? ` of ${data.target[k]}` : ""}`;
  });
  svg.setAttribute(
    "aria-label",
    `This block's throws per cell: ${summary.join("; ")}; outside either range: ${data.outside}`,
  );
  const scale = Math.max(1, ...data.counts, ...(data.target ?? []));
  for (let i1 = 0; i1 < n1; i1++) {
    for (let i2 = 0; i2 < n2; i2++) drawCell(svg, data, { n1, n2, left, top, cell, scale }, i1, i2);
  }
  data.distanceEdges.forEach((edge, i) => {
    svg.append(
      el("text", { x: left - 6, y: top + (n1 - i) * cell + 4, "text-anchor": "end", class: "tick" }, edge.toFixed(1)),
    );
  });
  data.lateralEdges.forEach((edge, i) => {
    svg.append(
      el(
        "text",
        { x: left + (n2 - i) * cell, y: top + n1 * cell + 16, "text-anchor": "middle", class: "tick" },
        edge.toFixed(1),
      ),
    );
  });
  const legend = data.target ? "count/target · " : "";
  svg.append(
    el(
      "text",
      { x: left, y: height - 8, class: "legend" },
      `${legend}rows: distance (m) · columns: lateral (m, robot's left ←) · outside: ${data.outside}`,
    ),
  );
  return svg;
}
