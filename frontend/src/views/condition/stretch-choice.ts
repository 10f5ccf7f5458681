// Which stretch the condition tab shows: the one the person last chose, kept in this
// browser like the settings, else the console's default (GET /api/condition/default-stretch:
// where the fleet's robots inspect now or last did, else the archive's newest inspection).
import { formatChainage } from "../../format.ts";

/** The strip form's fields as typed (`highway`, `direction`, `chainage_min`, …). */
export type StretchFields = Record<string, string>;

/** The console's default, with why it was chosen (backend/default_stretch.py). */
export interface DefaultStretch {
  highway: string;
  direction: "up" | "down";
  chainage_min: number;
  chainage_max: number;
  source: "robot" | "last_session" | "archive";
  robot_id: string;
  session_id: string;
}

export const CONDITION_KEY = "guardrail.condition";
const FIELDS = ["highway", "direction", "chainage_min", "chainage_max", "fails_within_months"];

/** The stretch last shown at the person's request, or null (none yet, or not readable). */
export function chosenStretch(): StretchFields | null {
  if (typeof localStorage === "undefined") return null;
  try {
    const value: unknown = JSON.parse(localStorage.getItem(CONDITION_KEY) ?? "null");
    if (typeof value !== "object" || value === null) return null;
    const fields = value as Record<string, unknown>;
    return Object.fromEntries(FIELDS.map((k) => [k, typeof fields[k] === "string" ? fields[k] : ""]));
  } catch {
    return null; // a hand-edited value: fall back to the default
  }
}

/** Remember the stretch the person asked for (the form's fields as typed). */
export function chooseStretch(fields: StretchFields): void {
  localStorage.setItem(CONDITION_KEY, JSON.stringify(Object.fromEntries(FIELDS.map((k) => [k, fields[k] ?? ""]))));
}

/** The console's default as the form shows it: stakes `K12+000.0`, no month filter. */
export function fieldsOfStretch(s: DefaultStretch): StretchFields {
  return {
    highway: s.highway,
    direction: s.direction,
    chainage_min: formatChainage(s.chainage_min),
    chainage_max: formatChainage(s.chainage_max),
    fails_within_months: "",
  };
}
