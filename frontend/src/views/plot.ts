// Live plot on a canvas: control distance vs its target (left axis) and speed vs
// the commanded speed (right axis), the last HISTORY_S seconds of the selected robot.
import { HISTORY_S, store, type Sample } from "../state";

const COLOURS = {
  distance: "#1f6fd1",
  target: "#1f6fd1",
  speed: "#1a9b50",
  cmd: "#1a9b50",
  grid: "#d8dde3",
  text: "#44505c",
};

function extent(values: number[], pad: number): [number, number] {
  let lo = Math.min(...values);
  let hi = Math.max(...values);
  if (!Number.isFinite(lo) || !Number.isFinite(hi)) return [0, 1];
  if (hi - lo < pad) {
    const mid = (hi + lo) / 2;
    lo = mid - pad / 2;
    hi = mid + pad / 2;
  }
  return [lo, hi];
}

export function renderPlot(canvas: HTMLCanvasElement): void {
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

  const samples: Sample[] = (store.selected && store.history.get(store.selected)) || [];
  const left = 44;
  const right = w - 58;
  const top = 18;
  const bottom = hgt - 20;
  const now = performance.now();
  const x = (tMs: number) => right - ((now - tMs) / (HISTORY_S * 1000)) * (right - left);

  ctx.strokeStyle = COLOURS.grid;
  ctx.lineWidth = 1;
  ctx.strokeRect(left, top, right - left, bottom - top);
  ctx.fillStyle = COLOURS.text;
  for (let s = 0; s <= HISTORY_S; s += 30) {
    const gx = right - (s / HISTORY_S) * (right - left);
    ctx.fillText(s === 0 ? "now" : `-${s}s`, gx - 10, hgt - 6);
  }
  if (samples.length < 2) {
    ctx.fillText("waiting for telemetry…", left + 10, top + 20);
    return;
  }

  const dist = samples.flatMap((s) => [
    s.telemetry.control_distance_m ?? NaN,
    s.telemetry.control_distance_target_m,
  ]);
  const speed = samples.flatMap((s) => [s.telemetry.speed_mps, s.telemetry.speed_cmd_mps]);
  const [dLo, dHi] = extent(dist.filter(Number.isFinite), 2);
  const [vLo, vHi] = extent([0, ...speed.filter(Number.isFinite)], 0.2);
  const yd = (v: number) => bottom - ((v - dLo) / (dHi - dLo)) * (bottom - top);
  const yv = (v: number) => bottom - ((v - vLo) / (vHi - vLo)) * (bottom - top);

  const line = (get: (s: Sample) => number | null, y: (v: number) => number, colour: string, dash: number[]) => {
    ctx.strokeStyle = colour;
    ctx.setLineDash(dash);
    ctx.lineWidth = 1.6;
    ctx.beginPath();
    let pen = false;
    for (const s of samples) {
      const v = get(s);
      if (v == null || !Number.isFinite(v)) {
        pen = false;
        continue;
      }
      if (pen) ctx.lineTo(x(s.tMs), y(v));
      else ctx.moveTo(x(s.tMs), y(v));
      pen = true;
    }
    ctx.stroke();
    ctx.setLineDash([]);
  };
  line((s) => s.telemetry.control_distance_target_m, yd, COLOURS.target, [5, 4]);
  line((s) => s.telemetry.control_distance_m, yd, COLOURS.distance, []);
  line((s) => s.telemetry.speed_cmd_mps, yv, COLOURS.cmd, [5, 4]);
  line((s) => s.telemetry.speed_mps, yv, COLOURS.speed, []);

  ctx.fillStyle = COLOURS.distance;
  ctx.fillText(`${dHi.toFixed(1)} m`, 2, top + 4);
  ctx.fillText(`${dLo.toFixed(1)} m`, 2, bottom);
  ctx.fillStyle = COLOURS.speed;
  ctx.fillText(`${vHi.toFixed(2)} m/s`, right + 4, top + 4);
  ctx.fillText(`${vLo.toFixed(2)} m/s`, right + 4, bottom);
  ctx.fillStyle = COLOURS.text;
  ctx.fillText("control distance — / target - -   (left)      speed — / command - -   (right)", left + 6, top - 5);
}
