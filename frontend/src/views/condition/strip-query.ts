// The condition view's logic without DOM: its form read into the strip's query, the strip's
// series laid out for uPlot, and the words for a loss rate and a projected crossing.
import { formatNumber, parseChainage } from "../../format.ts";
import { t, translated } from "../../i18n/index.ts";
import type { KindTrend, StripSeries } from "../../office-types.ts";

export interface StripQuery {
  highway: string;
  direction: "up" | "down";
  chainage_min: number;
  chainage_max: number;
  fails_within_months: number | null;
}

/** The form's fields as the strip API takes them; throws naming the field that is wrong. */
export function stripQueryOf(fields: Record<string, string>): StripQuery {
  const highway = (fields.highway ?? "").trim();
  if (!highway) throw new RangeError(t("error.highway"));
  const direction = fields.direction;
  if (direction !== "up" && direction !== "down") throw new RangeError(t("error.direction", { text: String(direction) }));
  const stake = (name: string) => {
    try {
      return parseChainage(fields[name] ?? "");
    } catch (err) {
      throw new RangeError(`${name}: ${(err as Error).message}`);
    }
  };
  const [lo, hi] = [stake("chainage_min"), stake("chainage_max")];
  if (!(hi > lo)) throw new RangeError(t("error.stretchOrder", { lo, hi }));
  const months = (fields.fails_within_months ?? "").trim();
  const within = months ? Number(months) : null;
  if (within !== null && !(Number.isFinite(within) && within >= 0 && within <= 600)) {
    throw new RangeError(t("error.months", { text: months }));
  }
  return { highway, direction, chainage_min: lo, chainage_max: hi, fails_within_months: within };
}

/**
 * One kind's strip as uPlot's aligned columns: chainage, the readings' mean, then each limit
 * as a flat line at its threshold (one value per point, so the line spans the readings).
 */
export function stripColumns(series: StripSeries, stretch?: [number, number]): (number | null)[][] {
  const points = [...series.points].sort((a, b) => a.chainage_m - b.chainage_m);
  // The stretch's two ends carry no reading, only the limits, so each limit line runs the
  // whole stretch asked for, not just between the first and the last reading.
  const ends = stretch ?? [];
  const x = [...ends.slice(0, 1), ...points.map((p) => p.chainage_m), ...ends.slice(1)];
  const mean = [...ends.slice(0, 1).map(() => null), ...points.map((p) => p.mean), ...ends.slice(1).map(() => null)];
  return [x, mean, ...series.limits.map((l) => x.map(() => l.threshold))];
}

/** A unit as people write it; a count has none. */
export function unitText(unit: string): string {
  return unit === "um" ? "µm" : unit === "deg" ? "°" : unit === "count" ? "" : unit;
}

/**
 * `2.10 ± 0.30 µm/yr`, or null when the trend says there is not enough data (fewer than
 * three inspections, or an uncertainty larger than the rate).
 */
export function lossText(trend: Pick<KindTrend, "status" | "loss_per_year" | "uncertainty_per_year">, unit: string): string | null {
  if (trend.status !== "ok" || trend.loss_per_year == null) return null;
  const u = trend.uncertainty_per_year == null ? "" : ` ± ${formatNumber(trend.uncertainty_per_year, 2)}`;
  return `${formatNumber(trend.loss_per_year, 2)}${u} ${t("condition.perYear", { unit: unitText(unit) })}`;
}

/**
 * Why a trend has no rate, in the page's language from its `reason_code` (`3 inspections;
 * a rate needs at least 3`); the console's English words for a code this dashboard does not
 * know yet.
 */
export function reasonText(trend: Pick<KindTrend, "reason" | "reason_code" | "reason_params">, unit: string): string {
  const p = trend.reason_params ?? {};
  const perYear = (v: number | undefined) => formatNumber(v, 2, unitText(unit));
  const params = { inspections: p.inspections ?? "—", needed: p.needed ?? "—", uncertainty: perYear(p.uncertainty_per_year), rate: perYear(p.rate_per_year) };
  return (trend.reason_code && translated(`trend.reason.${trend.reason_code}`, params)) || trend.reason || "";
}

/** An ISO instant as its calendar date, `2027-03-01`. */
export function dateText(iso: string | null | undefined): string {
  return iso ? iso.slice(0, 10) : "—";
}
