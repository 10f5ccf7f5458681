// The archive's session track on uPlot: the 1 Hz telemetry in buckets, drawn as min–max
// bands of control distance (left axis) and speed (right axis) over the session.
import type uPlot from "uplot";
import type { TelemetryBucket } from "../backend-types";
import { h } from "../dom";
import { t } from "../i18n";
import { createUPlot, type PlotData, type PlotHandle, type PlotOptions } from "../uplot-chart";
import { DISTANCE_COLOUR, SPEED_COLOUR } from "./live-plot";

/** The longest bucket the telemetry API gives (a day). */
const BUCKET_MAX_S = 86_400;

/** Bucket length giving about `target` buckets over a session of this many ms; a session
 * still running after months gets a bucket a day (more buckets, not a refused request). */
export function bucketSecondsFor(durationMs: number, target = 300): number {
  return Math.min(BUCKET_MAX_S, Math.max(1, Math.ceil(durationMs / 1000 / target)));
}

const fill = (colour: string) => `${colour}33`;
/** The track drawn last: one session's track is shown at a time. */
let shown: PlotHandle | null = null;

/** Draw the track into `box` (replacing what is there); minutes from the session's start. */
export function drawTrack(box: HTMLElement, buckets: TelemetryBucket[], startMs: number, bucketS: number): void {
  shown?.destroy();
  shown = null;
  if (buckets.length === 0) {
    box.replaceChildren(h("p", { class: "empty" }, t("track.empty")));
    return;
  }
  box.replaceChildren();
  const minutes = buckets.map((b) => (Date.parse(b.start) + (bucketS * 1000) / 2 - startMs) / 60_000);
  const col = (edge: "minimum" | "maximum", field: string) => buckets.map((b) => b[edge][field] ?? null);
  const data = [
    minutes,
    col("minimum", "control_distance_m"),
    col("maximum", "control_distance_m"),
    col("maximum", "control_distance_target_m"),
    col("minimum", "speed_mps"),
    col("maximum", "speed_mps"),
  ] as PlotData;
  const line = (label: string, scale: string, stroke: string, extra: Partial<uPlot.Series> = {}) => ({
    label,
    scale,
    stroke,
    width: 1,
    points: { show: false },
    ...extra,
  });
  const options: PlotOptions = {
    scales: { x: { time: false }, m: { auto: true }, v: { auto: true } },
    axes: [
      { values: (_u, ticks) => ticks.map((m) => t("track.minutes", { n: +m.toFixed(1) })) },
      { scale: "m", label: "m", size: 50 },
      { scale: "v", label: "m/s", side: 1, size: 50, grid: { show: false } },
    ],
    series: [
      { label: t("track.elapsed") },
      line(t("track.distanceMin"), "m", DISTANCE_COLOUR),
      line(t("track.distanceMax"), "m", DISTANCE_COLOUR),
      line(t("plot.target"), "m", DISTANCE_COLOUR, { dash: [6, 4], width: 1.5 }),
      line(t("track.speedMin"), "v", SPEED_COLOUR),
      line(t("track.speedMax"), "v", SPEED_COLOUR),
    ],
    bands: [
      { series: [2, 1], fill: fill(DISTANCE_COLOUR) },
      { series: [5, 4], fill: fill(SPEED_COLOUR) },
    ],
  };
  shown = createUPlot(box, options, data, 180);
}
