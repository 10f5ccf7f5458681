// The audit view's filter form read into GET /api/audit's query: times typed in the browser's
// local time (datetime-local) are sent as instants with their offset; throws naming the field.
import { t } from "../i18n/index.ts";

export type AuditFilters = Record<"robot_id" | "person" | "action" | "since" | "until", string>;

function instant(name: string, text: string): string {
  if (!text) return "";
  const at = new Date(text);
  if (Number.isNaN(at.getTime())) throw new RangeError(t("error.instant", { name, text }));
  return at.toISOString();
}

export function auditFiltersOf(fields: Record<string, string>): AuditFilters {
  const text = (name: string) => (fields[name] ?? "").trim();
  const since = instant("since", text("since"));
  const until = instant("until", text("until"));
  if (since && until && until <= since) throw new RangeError(t("error.untilBeforeSince", { since, until }));
  return { robot_id: text("robot_id"), person: text("person"), action: text("action"), since, until };
}
