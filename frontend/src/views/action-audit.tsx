// The people's actions, for admins (GET /api/audit/actions): who signed in and who failed to,
// who created or changed an account, who made or revoked a token, who acknowledged what; each
// with the account, its role, the source address, the outcome and the time, newest first.
// Shown under the audit of commands on the Audit tab, only to an admin (the API refuses the
// others anyway).
import { formatClock } from "../format";
import { t, translated, type MessageKey } from "../i18n";
import type { ActionAuditRow, ActionOutcome } from "../office-types";
import { actionFiltersOf } from "./audit-filters";
import { dateText } from "./condition/strip-query";
import { EmptyRow, fieldsOf, HeaderRow, usePagedList } from "./paged-list";
import { TimeSpanInputs } from "./time-span-inputs";

const PAGE = 100;
/** The actions the console records today; another (a newer backend's) is listed, shown by
 * its wire name. */
const ACTIONS = [
  "sign_in",
  "sign_out",
  "account_created",
  "account_changed",
  "token_created",
  "token_revoked",
  "command",
  "acknowledge",
  "repair",
] as const;
const OUTCOMES: ActionOutcome[] = ["ok", "refused", "error"];
const ROLES = ["viewer", "operator", "admin"] as const;

/** The backend's words, as it recorded them: English, and marked so. */
function recorded(text: string) {
  return (
    <span class="msg" lang="en">
      {text}
    </span>
  );
}

function actionName(action: string) {
  return translated(`actionAudit.action.${action}`) ?? recorded(action.replaceAll("_", " "));
}

function roleName(role: string | null) {
  if (role === null) return "—";
  return translated(`role.${role}`) ?? recorded(role);
}

/** Why a sign-in was refused, in the page's language; anything else as recorded (an
 * account change's summary, a refusal's answer). */
function detailText(row: ActionAuditRow) {
  const d = row.detail;
  if (!d) return "";
  const why = translated(`actionAudit.why.${d.replaceAll(" ", "_")}`);
  if (why) return why;
  const throttled = /^throttled for (\d+) s$/.exec(d);
  if (throttled) return t("actionAudit.throttled", { n: throttled[1] });
  if (row.action === "account_created" && (ROLES as readonly string[]).includes(d)) return roleName(d);
  return recorded(d);
}

const COLUMNS: MessageKey[] = [
  "audit.col.time",
  "actionAudit.col.account",
  "actionAudit.col.role",
  "actionAudit.col.source",
  "audit.col.action",
  "actionAudit.col.target",
  "actionAudit.col.outcome",
  "actionAudit.col.detail",
];

export function ActionAuditPanel() {
  const list = usePagedList<ActionAuditRow>("/api/audit/actions", "before", PAGE);
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    try {
      void list.load(actionFiltersOf(fieldsOf(e.currentTarget as HTMLFormElement)));
    } catch (err) {
      list.setError((err as Error).message);
    }
  };
  return (
    <section class="panel" id="action-audit">
      <h2>{t("actionAudit.title")}</h2>
      <form class="filters" id="action-audit-form" onSubmit={submit}>
        <input name="account" placeholder={t("actionAudit.col.account")} size={10} />
        <select name="action">
          <option value="">{t("audit.anyAction")}</option>
          {ACTIONS.map((a) => <option value={a}>{t(`actionAudit.action.${a}`)}</option>)}
        </select>
        <select name="outcome">
          <option value="">{t("actionAudit.anyOutcome")}</option>
          {OUTCOMES.map((o) => <option value={o}>{t(`actionAudit.outcome.${o}`)}</option>)}
        </select>
        <TimeSpanInputs />
      </form>
      {list.error && <p class="error">{list.error}</p>}
      <div class="scroll">
        <table class="grid" id="action-audit-table">
          <HeaderRow keys={COLUMNS} />
          <tbody>
            {list.rows.map((r) => (
              <tr
                key={r.id}
                data-id={r.id}
                data-action={r.action}
                data-account={r.account ?? ""}
                data-outcome={r.outcome}
                data-source={r.source}
              >
                <td>{`${dateText(r.at)} ${formatClock(r.at)}`}</td>
                <td data-field="account">{r.account ?? "—"}</td>
                <td data-field="role">{roleName(r.role)}</td>
                <td data-field="source">{r.source}</td>
                <td data-field="action">{actionName(r.action)}</td>
                <td data-field="target">{r.target ? recorded(r.target) : "—"}</td>
                <td data-field="outcome">
                  <span class={`outcome outcome-${r.outcome}`}>{t(`actionAudit.outcome.${r.outcome}`)}</span>
                </td>
                <td data-field="detail">{detailText(r)}</td>
              </tr>
            ))}
            {list.rows.length === 0 && <EmptyRow columns={COLUMNS.length} text={t("audit.none")} />}
          </tbody>
        </table>
      </div>
      {list.next && (
        <button type="button" id="action-audit-more" onClick={() => void list.more()}>
          {t("audit.older")}
        </button>
      )}
    </section>
  );
}
