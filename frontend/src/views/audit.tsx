// The audit, visible: who sent which command to which robot and the robot's answer, who
// acknowledged which alarm and defect, who recorded which repair; filtered by robot, person,
// kind of act and time, newest first, page by page. An admin sees the people's own actions
// below it (sign-ins, account and token changes: ./action-audit).
import { useEffect, useState } from "preact/hooks";
import { may, onUserChange } from "../auth";
import { formatChainage, formatClock, humanise } from "../format";
import { nameOf, t, type MessageKey } from "../i18n";
import type { AuditAction, AuditEntry } from "../office-types";
import { ActionAuditPanel } from "./action-audit";
import { auditFiltersOf } from "./audit-filters";
import { dateText } from "./condition/strip-query";
import { EmptyRow, fieldsOf, HeaderRow, usePagedList } from "./paged-list";

const PAGE = 100;
const ACTIONS: AuditAction[] = ["command", "alarm_acknowledged", "defect_acknowledged", "repair"];

/** The robot's (or the link's) own words, as the event log shows them: not the console's. */
function words(text: unknown) {
  return <span class="msg">{String(text)}</span>;
}

function answer(d: Record<string, unknown>) {
  if (d.answered_at == null) return d.reason ? words(d.reason) : t("audit.noAnswer");
  if (d.accepted === true) return t("audit.accepted");
  if (!d.reason) return t("audit.refused");
  return <>{t("audit.refusedBecause", { reason: "" })}{words(d.reason)}</>;
}

function detail(e: AuditEntry) {
  const d = e.detail;
  switch (e.action) {
    case "command":
      return answer(d);
    case "alarm_acknowledged":
      return `${String(d.message ?? "")}${d.note ? ` — ${String(d.note)}` : ""}`;
    case "defect_acknowledged":
      return `${String(d.highway_code ?? "")} ${String(d.direction ?? "")} ${formatChainage(d.chainage_m as number)}${d.note ? ` — ${String(d.note)}` : ""}`;
    case "repair":
      return `${t("audit.asset", { id: String(d.asset_id) })}${d.note ? ` — ${String(d.note)}` : ""}`;
  }
}

const COLUMNS: MessageKey[] = ["audit.col.time", "audit.person", "audit.col.action", "audit.robot", "audit.col.subject", "audit.col.detail"];

export function AuditView() {
  // Redrawn as soon as the person changes (signed out, another signed in on this page): the
  // people's audit must not wait for the live store's next change to leave a viewer's screen.
  const [, redraw] = useState(0);
  useEffect(() => onUserChange(() => redraw((n) => n + 1)), []);
  return (
    <>
      <ActsPanel />
      {may("admin") && <ActionAuditPanel />}
    </>
  );
}

function ActsPanel() {
  const list = usePagedList<AuditEntry>("/api/audit", "before", PAGE);
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    try {
      void list.load(auditFiltersOf(fieldsOf(e.currentTarget as HTMLFormElement)));
    } catch (err) {
      list.setError((err as Error).message);
    }
  };
  return (
    <section class="panel">
      <h2>{t("audit.title")}</h2>
      <form class="filters" id="audit-form" onSubmit={submit}>
        <input name="robot_id" placeholder={t("audit.robot")} size={8} />
        <input name="person" placeholder={t("audit.person")} size={10} />
        <select name="action">
          <option value="">{t("audit.anyAction")}</option>
          {ACTIONS.map((a) => <option value={a}>{t(`audit.action.${a}`)}</option>)}
        </select>
        <label>
          {t("audit.since")} <input name="since" type="datetime-local" step={1} />
        </label>
        <label>
          {t("audit.until")} <input name="until" type="datetime-local" step={1} />
        </label>
        <button type="submit">{t("measurements.filter")}</button>
      </form>
      {list.error && <p class="error">{list.error}</p>}
      <div class="scroll">
        <table class="grid" id="audit-table">
          <HeaderRow keys={COLUMNS} />
          <tbody>
            {list.rows.map((e) => (
              <tr key={`${e.action}-${e.subject_id}`} data-action={e.action} data-person={e.person} data-robot={e.robot_id ?? ""}>
                <td>{`${dateText(e.at)} ${formatClock(e.at)}`}</td>
                <td data-field="person">{e.person}</td>
                <td>{t(`audit.action.${e.action}`)}</td>
                <td>{e.robot_id ?? "—"}</td>
                <td data-field="subject">{e.action === "command" ? nameOf("command", e.subject) : humanise(e.subject)}</td>
                <td data-field="detail">{detail(e)}</td>
              </tr>
            ))}
            {list.rows.length === 0 && <EmptyRow columns={COLUMNS.length} text={t("audit.none")} />}
          </tbody>
        </table>
      </div>
      {list.next && (
        <button type="button" id="audit-more" onClick={() => void list.more()}>
          {t("audit.older")}
        </button>
      )}
    </section>
  );
}
