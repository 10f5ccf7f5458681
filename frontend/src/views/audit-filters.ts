// The audit view's filter forms read into GET /api/audit's query and (admins) GET
// /api/audit/actions': times typed in the browser's local time (datetime-local) are sent as
// instants with their offset; throws naming the field.
import { t } from "../i18n/index.ts";

export type AuditFilters = Record<"robot_id" | "person" | "action" | "since" | "until", string>;
export type ActionFilters = Record<"account" | "action" | "outcome" | "since" | "until", string>;

function instant(name: string, text: string): string {
  if (!text) return "";
  const at = new Date(text);
  if (Number.isNaN(at.getTime())) throw new RangeError(t("error.instant", { name, text }));
  return at.toISOString();
}

function span(text: (name: string) => string): { since: string; until: string } {
  const since = instant("since", text("since"));
  const until = instant("until", text("until"));
  if (since && until && until <= since) throw new RangeError(t("error.untilBeforeSince", { since, until }));
  return { since, until };
}

function reader(fields: Record<string, string>) {
  return (name: string) => (fields[name] ?? "").trim();
}

export function auditFiltersOf(fields: Record<string, string>): AuditFilters {
  const text = reader(fields);
  return { robot_id: text("robot_id"), person: text("person"), action: text("action"), ...span(text) };
}

/** The people's actions form (admins): account, action, outcome and the time span. */
export function actionFiltersOf(fields: Record<string, string>): ActionFilters {
  const text = reader(fields);
  return { account: text("account"), action: text("action"), outcome: text("outcome"), ...span(text) };
}
