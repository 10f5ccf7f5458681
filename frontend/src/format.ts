// Formatting helpers: what the operator reads must be unambiguous at a glance. Numbers and
// times follow the page's language (i18n `locale()`), speeds and road chainage the settings.
import { locale, t } from "./i18n/index.ts";
import { settings } from "./settings.ts";

/** Chainage in metres → highway stake notation `K12+345.6` (km + metres, one decimal). */
export function formatChainage(metres: number | null | undefined): string {
  if (metres == null || !Number.isFinite(metres)) return "—";
  const sign = metres < 0 ? "-" : "";
  // Round to decimetres first so 12999.96 m reads K13+000.0, never K12+1000.0.
  const dm = Math.round(Math.abs(metres) * 10);
  const km = Math.floor(dm / 10000);
  const rest = (dm % 10000) / 10;
  return `${sign}K${km}+${rest.toFixed(1).padStart(5, "0")}`;
}

/** Route chainage of an odometry reading: start chainage plus or minus the distance driven. */
export function routeChainage(
  odometryM: number,
  route: { start_chainage_m: number; direction: "up" | "down" } | null | undefined,
): number {
  if (!route) return odometryM;
  return route.start_chainage_m + (route.direction === "down" ? -odometryM : odometryM);
}

/** A number with fixed decimals and its unit, or an em dash when the value is missing. */
export function formatNumber(
  value: number | null | undefined,
  digits: number,
  unit = "",
): string {
  if (value == null || !Number.isFinite(value)) return "—";
  // A value that rounds to zero reads 0.00, never -0.00.
  const shown = Math.abs(value) < 0.5 * 10 ** -digits ? 0 : value;
  const text = new Intl.NumberFormat(locale(), {
    minimumFractionDigits: digits,
    maximumFractionDigits: digits,
    useGrouping: false,
  }).format(shown);
  return unit ? `${text} ${unit}` : text;
}

/** A number with at most `digits` decimals (trailing zeros dropped), in the page's language. */
export function formatUpTo(value: number, digits: number): string {
  return new Intl.NumberFormat(locale(), { maximumFractionDigits: digits, useGrouping: false }).format(value);
}

/** A speed in the unit of the settings (m/s or km/h); `unit` false leaves the unit off. */
export function formatSpeed(mps: number | null | undefined, unit = true): string {
  const kmh = settings().speedUnit === "kmh";
  const value = mps == null || !kmh ? mps : mps * 3.6;
  return formatNumber(value, kmh ? 1 : 2, unit ? speedUnitName() : "");
}

export function speedUnitName(): string {
  return settings().speedUnit === "kmh" ? "km/h" : "m/s";
}

/** Road chainage as the settings want it: `K12+345.6`, or `12345.6 m`. */
export function formatRoadChainage(metres: number | null | undefined): string {
  return settings().chainage === "metres" ? formatNumber(metres, 1, "m") : formatChainage(metres);
}

/** State of charge 0..1 → `87 %`. */
export function formatPercent(fraction: number | null | undefined): string {
  if (fraction == null || !Number.isFinite(fraction)) return "—";
  return `${Math.round(fraction * 100)} %`;
}

/** ISO time → local `HH:MM:SS` for logs; the full ISO stays in the tooltip. */
export function formatClock(iso: string | null | undefined): string {
  if (!iso) return "—";
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return iso;
  return d.toLocaleTimeString(locale(), { hour12: false });
}

/** ISO time → local date and time in the page's language, for the archive. */
export function formatDateTime(iso: string | null | undefined): string {
  if (!iso) return "—";
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString(locale(), { hour12: false });
}

/** Time since an instant (epoch ms or ISO text), as `3 s ago` / `2 min ago`. */
export function formatAge(when: number | string | null | undefined, nowMs: number): string {
  if (when == null || when === "") return t("age.never");
  const thenMs = typeof when === "number" ? when : new Date(when).getTime();
  const s = Math.max(0, (nowMs - thenMs) / 1000);
  if (!Number.isFinite(s)) return "—";
  if (s < 90) return t("age.seconds", { n: Math.round(s) });
  if (s < 5400) return t("age.minutes", { n: Math.round(s / 60) });
  return t("age.hours", { n: Math.round(s / 3600) });
}

/** `obstacle_crossing` → `obstacle crossing`. */
export function humanise(name: string | null | undefined): string {
  return name ? name.replaceAll("_", " ") : "—";
}

/** `K12+345.6` or plain metres `12345.6` → metres; throws naming the accepted forms. */
export function parseChainage(text: string): number {
  const s = text.trim().toUpperCase();
  const stake = /^K(\d+)\+(\d+(?:\.\d+)?)$/.exec(s);
  if (stake) {
    const metres = Number(stake[2]);
    if (metres >= 1000) throw new RangeError(t("error.stakeMetres", { text }));
    return Number(stake[1]) * 1000 + metres;
  }
  if (/^\d+(\.\d+)?$/.test(s)) return Number(s);
  throw new RangeError(t("error.chainage", { text }));
}

/** The coating spacing typed in, or null (empty) for the standard profile's; the robot API
 * takes 2–100 000 m. */
export function parseCoatingSpacing(text: string): number | null {
  if (!text.trim()) return null;
  const value = Number(text);
  if (!Number.isFinite(value) || value < 2 || value > 100_000) {
    throw new RangeError(t("error.coatingSpacing", { text }));
  }
  return value;
}

/**
 * A simulated session's day typed as `2027-06-01` → that day at 09:00 UTC as ISO text, or null
 * (empty: today, the robot's own clock). Simulated robots only; a real robot refuses it.
 */
export function parseSessionDate(text: string): string | null {
  const s = text.trim();
  if (!s) return null;
  const day = /^(\d{4})-(\d{2})-(\d{2})$/.exec(s);
  const at = day ? new Date(`${s}T09:00:00Z`) : null;
  if (!at || Number.isNaN(at.getTime()) || at.toISOString().slice(0, 10) !== s) {
    throw new RangeError(t("error.sessionDate", { text }));
  }
  return at.toISOString();
}

/** Inverse of {@link routeChainage}: road chainage → metres driven from the session's start. */
export function odometryOf(
  roadM: number,
  route: { start_chainage_m: number; direction: "up" | "down" } | null | undefined,
): number {
  if (!route) return roadM;
  return route.direction === "down" ? route.start_chainage_m - roadM : roadM - route.start_chainage_m;
}
