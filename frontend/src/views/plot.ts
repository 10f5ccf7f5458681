// Live plot: control distance vs its target (left axis) and speed vs the
// commanded speed (right axis), the last HISTORY_S seconds of the selected robot.
import { drawChart } from "../chart";
import { HISTORY_S, store, type Sample } from "../state";

export const DISTANCE_COLOUR = "#1f6fd1";
export const SPEED_COLOUR = "#1a9b50";
export const DISTANCE_LEGEND = "control distance — / target - -  (left)     speed — / command - -  (right)";

export function renderPlot(canvas: HTMLCanvasElement): void {
  const samples: Sample[] = (store.selected && store.history.get(store.selected)) || [];
  const now = performance.now();
  const at = (s: Sample) => (s.tMs - now) / 1000;
  const line = (get: (s: Sample) => number | null) =>
    samples.map((s): [number, number | null] => [at(s), get(s)]);
  const ticks: Array<[number, string]> = [];
  for (let s = HISTORY_S; s >= 0; s -= 30) ticks.push([-s, s === 0 ? "now" : `-${s}s`]);
  drawChart(canvas, {
    xMin: -HISTORY_S,
    xMax: 0,
    xTicks: ticks,
    leftUnit: "m",
    rightUnit: "m/s",
    leftMinSpan: 2,
    rightMinSpan: 0.2,
    rightFromZero: true,
    legend: DISTANCE_LEGEND,
    empty: "waiting for telemetry…",
    series: samples.length < 2 ? [] : [
      { colour: DISTANCE_COLOUR, axis: "left", dashed: true, line: line((s) => s.telemetry.control_distance_target_m) },
      { colour: DISTANCE_COLOUR, axis: "left", line: line((s) => s.telemetry.control_distance_m) },
      { colour: SPEED_COLOUR, axis: "right", dashed: true, line: line((s) => s.telemetry.speed_cmd_mps) },
      { colour: SPEED_COLOUR, axis: "right", line: line((s) => s.telemetry.speed_mps) },
    ],
  });
}
