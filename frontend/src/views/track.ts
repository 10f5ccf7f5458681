// The archive's session track: the 1 Hz telemetry in buckets, drawn as min–max
// bands of control distance (left axis) and speed (right axis) over the session.
import type { TelemetryBucket } from "../backend-types";
import { drawChart } from "../chart";
import { DISTANCE_COLOUR, SPEED_COLOUR } from "./plot";

/** Bucket length giving about `target` buckets over a session of this many ms. */
export function bucketSecondsFor(durationMs: number, target = 300): number {
  return Math.max(1, Math.ceil(durationMs / 1000 / target));
}

export function drawTrack(canvas: HTMLCanvasElement, buckets: TelemetryBucket[], startMs: number, bucketS: number): void {
  const minutes = (b: TelemetryBucket) => (Date.parse(b.start) + (bucketS * 1000) / 2 - startMs) / 60_000;
  const band = (field: string) =>
    buckets.map((b): [number, number | null, number | null] => [minutes(b), b.minimum[field], b.maximum[field]]);
  const line = (field: string) => buckets.map((b): [number, number | null] => [minutes(b), b.maximum[field]]);
  const xMax = Math.max(1, ...buckets.map(minutes));
  const step = xMax > 60 ? 15 : xMax > 20 ? 5 : 1;
  const ticks: Array<[number, string]> = [];
  for (let m = 0; m <= xMax; m += step) ticks.push([m, `${m} min`]);
  drawChart(canvas, {
    xMin: 0,
    xMax,
    xTicks: ticks,
    leftUnit: "m",
    rightUnit: "m/s",
    leftMinSpan: 2,
    rightMinSpan: 0.2,
    rightFromZero: true,
    legend: "control distance min–max ▮ / target - -  (left)     speed min–max ▮  (right)",
    empty: "no telemetry archived for this session",
    series: buckets.length === 0 ? [] : [
      { colour: DISTANCE_COLOUR, axis: "left", band: band("control_distance_m") },
      { colour: DISTANCE_COLOUR, axis: "left", dashed: true, line: line("control_distance_target_m") },
      { colour: SPEED_COLOUR, axis: "right", band: band("speed_mps") },
    ],
  });
}
