// The Alarms tab: every alarm of the console, live ones first as the backend pushes them, then
// the history page by page (it survives a reload and a restart of the backend: it is stored).
// Active, acknowledged and cleared are told apart at a glance; an operator acknowledges an
// active one once, with a note, for every dashboard.
import { useState } from "preact/hooks";
import { ApiError } from "../api";
import { may } from "../auth";
import { formatClock } from "../format";
import { nameOf, t, type MessageKey } from "../i18n";
import type { AlarmRow } from "../office-types";
import { store } from "../state";
import { acknowledgeAlarms, alarmMessage, alarmSource, clearedCause } from "./alarms";
import { dateText } from "./condition/strip-query";
import { EmptyRow, HeaderRow, usePagedList } from "./paged-list";

const PAGE = 100;

function when(iso: string | null): string {
  return iso ? `${dateText(iso)} ${formatClock(iso)}` : "—";
}

function Acknowledge({ alarm }: { alarm: AlarmRow }) {
  const [error, setError] = useState<string | null>(null);
  if (alarm.state !== "active" || !may("operator")) return null;
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const note = String(new FormData(e.currentTarget as HTMLFormElement).get("note") ?? "");
    acknowledgeAlarms([alarm], note).catch((err) => setError(err instanceof ApiError ? err.message : String(err)));
  };
  return (
    <form class="inline" onSubmit={submit}>
      <input name="note" placeholder={t("defects.note")} size={12} maxLength={500} />
      <button type="submit" data-alarm-ack={alarm.id}>{t("alarms.acknowledge")}</button>
      {error && <span class="error">{error}</span>}
    </form>
  );
}

function Row({ a }: { a: AlarmRow }) {
  return (
    <tr data-alarm={a.id} data-state={a.state} data-kind={a.kind} class={`alarm-row alarm-${a.state}`}>
      <td>
        <span class={`state state-${a.state}`}>{t(`alarms.state.${a.state}`)}</span>
      </td>
      <td class={`sev-${a.severity}`}>{nameOf("severity", a.severity)}</td>
      <td data-field="source">{alarmSource(a)}</td>
      <td>{nameOf("event", a.kind)}</td>
      <td class="msg">
        {alarmMessage(a)}
        {a.raise_count > 1 && <small>{t("alarms.repeated", { count: a.raise_count })}</small>}
      </td>
      <td>{when(a.raised_at)}</td>
      <td data-field="acknowledged">
        {a.acknowledged_by ? t("alarms.ackedBy", { person: a.acknowledged_by, time: when(a.acknowledged_at), note: a.acknowledged_note || "—" }) : <Acknowledge alarm={a} />}
      </td>
      <td data-field="cleared" data-cause={a.cleared_by ?? ""}>
        {a.cleared_at ? t("alarms.clearedBy", { cause: clearedCause(a.cleared_by), time: when(a.cleared_at) }) : "—"}
      </td>
    </tr>
  );
}

const COLUMNS: MessageKey[] = [
  "alarms.col.state",
  "alarms.col.severity",
  "alarms.col.robot",
  "alarms.col.kind",
  "alarms.col.message",
  "alarms.col.raised",
  "alarms.col.acknowledged",
  "alarms.col.cleared",
];

export function AlarmsView() {
  const list = usePagedList<AlarmRow>("/api/alarms", "before", PAGE);
  // What the live link pushed is newer than the page fetched: it wins, and new alarms go on top.
  const byId = new Map(list.rows.map((a) => [a.id, a]));
  for (const a of store.alarms.values()) {
    const fetched = byId.get(a.id);
    if (!fetched || fetched.revision < a.revision) byId.set(a.id, a);
  }
  const rows = [...byId.values()].sort((a, b) => b.id - a.id);
  const live = rows.filter((a) => a.state !== "cleared");
  const counts = { active: live.filter((a) => a.state === "active").length, acknowledged: live.filter((a) => a.state === "acknowledged").length };
  return (
    <section class="panel">
      <h2>
        {t("alarms.title")}{" "}
        <small id="alarm-counts" data-active={counts.active} data-acknowledged={counts.acknowledged}>
          {t("alarms.counts", counts)}
        </small>{" "}
        <button type="button" onClick={() => void list.load({})}>
          {t("alarms.refresh")}
        </button>
      </h2>
      {list.error && <p class="error">{list.error}</p>}
      <div class="scroll">
        <table class="grid" id="alarm-history">
          <HeaderRow keys={COLUMNS} />
          <tbody>
            {rows.map((a) => <Row key={a.id} a={a} />)}
            {rows.length === 0 && <EmptyRow columns={COLUMNS.length} text={t("alarms.none")} />}
          </tbody>
        </table>
      </div>
      {list.next !== null && (
        <button type="button" id="alarms-more" onClick={() => void list.more()}>
          {t("alarms.older")}
        </button>
      )}
    </section>
  );
}
