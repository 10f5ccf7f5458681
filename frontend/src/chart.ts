// A small two-axis line chart on a canvas, shared by the live plot and the
// archive's session track. A series is a line, or a min–max band (archive buckets).

export interface Series {
  colour: string;
  axis: "left" | "right";
  dashed?: boolean;
  /** [x, y] points; a null y breaks the line. */
  line?: Array<[number, number | null]>;
  /** [x, low, high] points drawn as a translucent band. */
  band?: Array<[number, number | null, number | null]>;
}

export interface ChartSpec {
  xMin: number;
  xMax: number;
  xTicks: Array<[number, string]>;
  leftUnit: string;
  rightUnit: string;
  /** Smallest span of each axis, so a flat signal is not blown up into noise. */
  leftMinSpan: number;
  rightMinSpan: number;
  /** Force 0 into the right axis (speeds). */
  rightFromZero?: boolean;
  legend: string;
  empty: string;
  series: Series[];
}

const INK = "#44505c";
const GRID = "#d8dde3";

function extent(values: number[], minSpan: number): [number, number] {
  if (values.length === 0) return [0, 1];
  let lo = Math.min(...values);
  let hi = Math.max(...values);
  if (hi - lo < minSpan) {
    const mid = (hi + lo) / 2;
    lo = mid - minSpan / 2;
    hi = mid + minSpan / 2;
  }
  return [lo, hi];
}

function axisValues(spec: ChartSpec, axis: "left" | "right"): number[] {
  const out: number[] = [];
  for (const s of spec.series) {
    if (s.axis !== axis) continue;
    for (const [, y] of s.line ?? []) if (y != null && Number.isFinite(y)) out.push(y);
    for (const [, lo, hi] of s.band ?? []) {
      if (lo != null && Number.isFinite(lo)) out.push(lo);
      if (hi != null && Number.isFinite(hi)) out.push(hi);
    }
  }
  return out;
}

export function drawChart(canvas: HTMLCanvasElement, spec: ChartSpec): void {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const hgt = canvas.clientHeight;
  if (w === 0 || hgt === 0) return;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(hgt * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(hgt * dpr);
  }
  const ctx = canvas.getContext("2d");
  if (!ctx) return;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, hgt);
  ctx.font = "11px system-ui, sans-serif";

  const left = 48;
  const right = w - 58;
  const top = 18;
  const bottom = hgt - 20;
  const span = spec.xMax - spec.xMin || 1;
  const x = (v: number) => left + ((v - spec.xMin) / span) * (right - left);

  ctx.strokeStyle = GRID;
  ctx.lineWidth = 1;
  ctx.strokeRect(left, top, right - left, bottom - top);
  ctx.fillStyle = INK;
  for (const [tx, label] of spec.xTicks) ctx.fillText(label, x(tx) - 10, hgt - 6);
  ctx.fillText(spec.legend, left + 6, top - 5);

  const leftValues = axisValues(spec, "left");
  const rightValues = axisValues(spec, "right");
  if (leftValues.length + rightValues.length === 0) {
    ctx.fillText(spec.empty, left + 10, top + 20);
    return;
  }
  const [lLo, lHi] = extent(leftValues, spec.leftMinSpan);
  const [rLo, rHi] = extent(spec.rightFromZero ? [0, ...rightValues] : rightValues, spec.rightMinSpan);
  const yOf = (axis: "left" | "right") => {
    const [lo, hi] = axis === "left" ? [lLo, lHi] : [rLo, rHi];
    return (v: number) => bottom - ((v - lo) / (hi - lo)) * (bottom - top);
  };

  for (const s of spec.series) {
    const y = yOf(s.axis);
    if (s.band?.length) {
      // The area between the lows and the highs, outlined, so a one-sample bucket
      // (low = high) still reads as a line; gaps (no data) split the area.
      const runs: Array<Array<[number, number, number]>> = [[]];
      for (const [bx, lo, hi] of s.band) {
        if (lo == null || hi == null || !Number.isFinite(lo) || !Number.isFinite(hi)) runs.push([]);
        else runs[runs.length - 1].push([x(bx), y(lo), y(hi)]);
      }
      ctx.fillStyle = `${s.colour}40`;
      ctx.strokeStyle = s.colour;
      ctx.lineWidth = 1;
      for (const run of runs.filter((r) => r.length)) {
        ctx.beginPath();
        run.forEach(([px, , hi], i) => (i ? ctx.lineTo(px, hi) : ctx.moveTo(px, hi)));
        for (const [px, lo] of [...run].reverse()) ctx.lineTo(px, lo);
        ctx.closePath();
        ctx.fill();
        ctx.stroke();
      }
    }
    if (s.line?.length) {
      ctx.strokeStyle = s.colour;
      ctx.setLineDash(s.dashed ? [5, 4] : []);
      ctx.lineWidth = 1.6;
      ctx.beginPath();
      let pen = false;
      for (const [px, py] of s.line) {
        if (py == null || !Number.isFinite(py)) {
          pen = false;
          continue;
        }
        if (pen) ctx.lineTo(x(px), y(py));
        else ctx.moveTo(x(px), y(py));
        pen = true;
      }
      ctx.stroke();
      ctx.setLineDash([]);
    }
  }

  const leftColour = spec.series.find((s) => s.axis === "left")?.colour ?? INK;
  const rightColour = spec.series.find((s) => s.axis === "right")?.colour ?? INK;
  ctx.fillStyle = leftColour;
  ctx.fillText(`${lHi.toFixed(1)} ${spec.leftUnit}`, 2, top + 4);
  ctx.fillText(`${lLo.toFixed(1)} ${spec.leftUnit}`, 2, bottom);
  ctx.fillStyle = rightColour;
  ctx.fillText(`${rHi.toFixed(2)} ${spec.rightUnit}`, right + 4, top + 4);
  ctx.fillText(`${rLo.toFixed(2)} ${spec.rightUnit}`, right + 4, bottom);
}
