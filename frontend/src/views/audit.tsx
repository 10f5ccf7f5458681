// The audit, visible: who sent which command to which robot and the robot's answer, who
// acknowledged which alarm and defect, who recorded which repair; filtered by robot, person,
// kind of act and time, newest first, page by page. An admin sees the people's own actions
// below it (sign-ins, account and token changes: ./action-audit).
import { useEffect, useState } from "preact/hooks";
import { may, onUserChange } from "../auth";
import { formatChainage, formatClock } from "../format";
import { nameOf, t, type MessageKey } from "../i18n";
import type { AlarmRow, AuditAction, AuditEntry } from "../office-types";
import { ActionAuditPanel } from "./action-audit";
import { alarmMessage, alarmSource } from "./alarms";
import { auditFiltersOf } from "./audit-filters";
import { dateText } from "./condition/strip-query";
import { defectName, repairName } from "./kind-names";
import { EmptyRow, fieldsOf, HeaderRow, usePagedList } from "./paged-list";
import { TimeSpanInputs } from "./time-span-inputs";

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

/** The person's note, after what the act was about. */
function note(d: Record<string, unknown>) {
  return d.note ? <> — <span data-field="note">{String(d.note)}</span></> : null;
}

function about(e: AuditEntry) {
  const d = e.detail;
  switch (e.action) {
    case "command":
      return answer(d);
    case "alarm_acknowledged": {
      // A defect's alarm is named by its place and reading in the page's language; another's
      // message is the robot's (or the link's) words.
      if (e.subject !== "defect" || !d.highway_code) return words(d.message ?? "");
      const alarm = { ...d, kind: e.subject, robot_id: e.robot_id } as unknown as AlarmRow;
      return t("audit.defectAlarm", { place: alarmSource(alarm), reading: alarmMessage(alarm) });
    }
    case "defect_acknowledged":
      return `${String(d.highway_code ?? "")} ${nameOf("direction", d.direction as string)} ${formatChainage(d.chainage_m as number)}`;
    case "repair":
      return t("audit.asset", { id: String(d.asset_id) });
  }
}

function detail(e: AuditEntry) {
  return <>{about(e)}{e.action !== "command" && note(e.detail)}</>;
}

/** What the act was about: the command, the alarm's kind, the defect's kind, the repair's. */
function subject(e: AuditEntry): string {
  switch (e.action) {
    case "command":
      return nameOf("command", e.subject);
    case "alarm_acknowledged":
      return nameOf("event", e.subject);
    case "defect_acknowledged":
      return defectName(e.subject);
    case "repair":
      return repairName(e.subject);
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
        <TimeSpanInputs />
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
                <td data-field="subject">{subject(e)}</td>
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
