// The defects view's filter form read into GET /api/defects' query (road chainage typed as
// K12+000 or metres); throws naming the field that is wrong.
import { parseChainage } from "../format.ts";
import { t } from "../i18n/index.ts";

export type DefectFilters = Record<
  "highway" | "direction" | "chainage_min" | "chainage_max" | "rule_id" | "severity" | "state",
  string
>;

export function defectFiltersOf(fields: Record<string, string>): DefectFilters {
  const text = (name: string) => (fields[name] ?? "").trim();
  const stake = (name: string) => {
    if (!text(name)) return "";
    try {
      return String(parseChainage(text(name)));
    } catch (err) {
      throw new RangeError(`${name}: ${(err as Error).message}`);
    }
  };
  const [lo, hi] = [stake("chainage_min"), stake("chainage_max")];
  if (lo && hi && Number(hi) < Number(lo)) throw new RangeError(t("error.rangeOrder", { lo, hi }));
  return {
    highway: text("highway"),
    direction: text("direction"),
    chainage_min: lo,
    chainage_max: hi,
    rule_id: text("rule_id"),
    severity: text("severity"),
    state: text("state"),
  };
}
