// Shapes of the backend's office API: shared alarms, the condition strip and an asset's
// history, the audit (backend/routes/alarms.py, condition.py, assets.py, audit.py).

export type AlarmState = "active" | "acknowledged" | "cleared";

/** One alarm, live or in the history (GET /api/alarms, and the live `alarm` frames). */
export interface AlarmRow {
  id: number;
  kind: string;
  robot_id: string | null;
  session_id: string | null;
  key: string;
  message: string;
  severity: "warning" | "alarm" | "fault" | string;
  state: AlarmState;
  raised_at: string;
  last_raised_at: string;
  raise_count: number;
  acknowledged_by: string | null;
  acknowledged_at: string | null;
  acknowledged_note: string | null;
  cleared_at: string | null;
  /** What ended it: an event kind (`estop_reset`, `link_restored`) or the console's cause. */
  cleared_by: string | null;
  revision: number;
  /** A defect alarm's place (its asset's highway, direction, road chainage in metres); null
   * for a robot's alarm and the console's own. */
  highway_code?: string | null;
  direction?: string | null;
  chainage_m?: number | null;
  /** A defect alarm's reading as the defect has it now (the kind, worst value, threshold). */
  measurement_kind?: string | null;
  worst_value?: number | null;
  threshold?: number | null;
  unit?: string | null;
}

/** A rule's limit on a kind of reading: below (`min`) or above (`max`) `threshold` fails. */
export interface Limit {
  rule_id: string;
  severity: "warning" | "fail" | string;
  test: string;
  threshold: number;
}

export interface StripPoint {
  asset_id: number;
  chainage_m: number;
  n: number;
  mean: number;
  minimum: number;
  maximum: number;
}

export interface StripSeries {
  kind: string;
  unit: string;
  limits: Limit[];
  points: StripPoint[];
}

export interface RankedAsset {
  asset_id: number;
  chainage_m: number;
  kind: string;
  inspections: number | null;
  latest_worst: number | null;
  loss_per_year: number | null;
  uncertainty_per_year: number | null;
  trend_status: string | null;
  failing_now: boolean;
  fails_at: string | null;
  limit: Limit;
}

/** GET /api/condition/strip: the latest session over a stretch, kind by kind, and its worst assets. */
export interface ConditionStrip {
  highway_code: string;
  direction: string;
  chainage_min_m: number;
  chainage_max_m: number;
  session_id: string | null;
  session_started_at: string | null;
  assets: number;
  series: StripSeries[];
  worst: RankedAsset[];
  /** How many assets were ranked: more than `worst.length` when the list was cut. */
  ranked: number;
}

export interface InspectionPoint {
  session_id: string;
  t: string;
  n: number;
  mean: number;
  minimum: number;
  maximum: number;
}

export interface KindTrend {
  inspections: number;
  /** `ok`, or `not enough data` (with `reason`). */
  status: string;
  /** Why there is no rate, in the console's English. */
  reason: string | null;
  /** The same as a stable code (`too_few_inspections`, `same_date`, `no_change`, `uncertain`),
   * with the numbers it names: the dashboard words it in the page's language. */
  reason_code: string | null;
  reason_params: Record<string, number>;
  loss_per_year: number | null;
  uncertainty_per_year: number | null;
}

export interface KindHistory {
  kind: string;
  unit: string;
  points: InspectionPoint[];
  trend: KindTrend | null;
  crossings: { limit: Limit; projected_at: string | null }[];
}

/** GET /api/assets/{id}: the asset with its history since its last repair. */
export interface AssetDetail {
  id: number;
  highway_code: string;
  direction: string;
  kind: string;
  chainage_m: number;
  label: string | null;
  history_since: string | null;
  repairs: { kind: string; repaired_at: string; repaired_by: string; note: string }[];
  history: KindHistory[];
}

export type AuditAction = "command" | "alarm_acknowledged" | "defect_acknowledged" | "repair";

/** One act of the audit (GET /api/audit): who did what, when, to which robot or thing. */
export interface AuditEntry {
  at: string;
  person: string;
  action: AuditAction;
  robot_id: string | null;
  subject: string;
  subject_id: number;
  detail: Record<string, unknown>;
}

/** How a person's action ended (inspection_db.audit.OUTCOMES). */
export type ActionOutcome = "ok" | "refused" | "error";

/** One of the people's actions (GET /api/audit/actions, admins only): a sign-in (or a
 * failed one), an account or token change, an acknowledgement; `role` is null when nobody
 * was signed in (a failed sign-in), `account` when the name given was no account. */
export interface ActionAuditRow {
  id: number;
  at: string;
  account: string | null;
  role: string | null;
  source: string;
  action: string;
  target: string | null;
  outcome: ActionOutcome;
  detail: string | null;
}

/** A keyset page of the archive API: `next` goes back as the cursor parameter. */
export interface Page<T> {
  data: T[];
  next: string | number | null;
}
