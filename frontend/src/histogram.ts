// The block's landing distances per interval against the target counts, as a small SVG chart.

const SVG = "http://www.w3.org/2000/svg";

function el(tag: string, attrs: Record<string, string | number>, text?: string): SVGElement {
  const element = document.createElementNS(SVG, tag);
  for (const [name, value] of Object.entries(attrs)) element.setAttribute(name, String(value));
  if (text !== undefined) element.textContent = text;
  return element;
}

export interface HistogramData {
  edges: number[]; // n + 1 interval edges in metres
  counts: number[]; // n counts of the block's valid throws
  target: number[] | null; // n target counts, when known
  outside: number; // throws outside the valid area
  highlight: number | null; // the interval the robot asks for
}

export function histogram(data: HistogramData): SVGSVGElement {
  const width = 480;
  const height = 220;
  const left = 34;
  const right = 10;
  const top = 14;
  const bottom = 40;
  const n = data.counts.length;
  const top_count = Math.max(2, ...data.counts, ...(data.target ?? []));
  const plotW = width - left - right;
  const plotH = height - top - bottom;
  const barW = plotW / n;
  const y = (count: number): number => top + plotH - (count / top_count) * plotH;
  const svg = document.createElementNS(SVG, "svg") as SVGSVGElement;
  svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
  svg.setAttribute("class", "histogram");
  svg.setAttribute("role", "img");
  const summary = data.counts.map((c, i) => `interval ${i + 1}: ${c}${data.target ? ` of ${data.target[i]}` : ""}`);
  svg.setAttribute("aria-label", `Landing distances this block: ${summary.join(", ")}; outside: ${data.outside}`);
  for (let tick = 0; tick <= top_count; tick += top_count > 8 ? 2 : 1) {
    svg.append(el("line", { x1: left, x2: width - right, y1: y(tick), y2: y(tick), class: "grid" }));
    svg.append(el("text", { x: left - 6, y: y(tick) + 4, "text-anchor": "end", class: "tick" }, String(tick)));
  }
  data.counts.forEach((count, i) => {
    const x = left + i * barW;
    const cls = i === data.highlight ? "bar bar-target" : "bar";
    svg.append(el("rect", { x: x + 4, y: y(count), width: barW - 8, height: y(0) - y(count), class: cls }));
    if (count > 0)
      svg.append(
        el("text", { x: x + barW / 2, y: y(count) - 3, "text-anchor": "middle", class: "count" }, String(count)),
      );
    const target = data.target?.[i];
    if (target !== undefined) {
      svg.append(el("line", { x1: x + 2, x2: x + barW - 2, y1: y(target), y2: y(target), class: "target-line" }));
    }
  });
  data.edges.forEach((edge, i) => {
    svg.append(
      el(
        "text",
        { x: left + i * barW, y: height - bottom + 16, "text-anchor": "middle", class: "tick" },
        edge.toFixed(1),
      ),
    );
  });
  svg.append(el("line", { x1: left, x2: width - right, y1: y(0), y2: y(0), class: "axis" }));
  const legend = data.target ? "bars: this block · line: target · " : "";
  svg.append(
    el(
      "text",
      { x: left, y: height - 6, class: "legend" },
      `${legend}landing distance (m) · outside the area: ${data.outside}`,
    ),
  );
  return svg;
}
