// The alarm bar and the alarms tab's tally. The bar shows the backend's shared alarms that
// nobody has acknowledged yet (alarm and fault severity), and those only this page knows of
// (an E-STOP the backend never answered). Acknowledging is once, for every dashboard: the
// backend pushes the change to all of them; this page's own alarms are dismissed here.
import { render } from "preact";
import { api, ApiError } from "../api";
import { may } from "../auth";
import { formatClock, formatNumber, formatRoadChainage } from "../format";
import { nameOf, t, translated } from "../i18n";
import type { AlarmRow } from "../office-types";
import { store } from "../state";
import { unitText } from "./condition/strip-query";
import { kindName, repairName } from "./kind-names";

const LOUD = new Set(["alarm", "fault"]);

interface Shown {
  severity: string;
  robot: string;
  t: string;
  what: string;
  message: string;
}

function newestFirst(a: { t: string }, b: { t: string }): number {
  return b.t.localeCompare(a.t);
}

/**
 * Whose or where an alarm is: a defect's place (`G4 up K12+345.0`, in the page's language),
 * else its robot, else the console's own (an alarm of neither a road asset nor a robot).
 */
export function alarmSource(a: AlarmRow): string {
  if (a.highway_code && a.direction && a.chainage_m != null) {
    return t("alarms.place", {
      highway: a.highway_code,
      direction: nameOf("direction", a.direction),
      chainage: formatRoadChainage(a.chainage_m),
    });
  }
  return a.robot_id ?? t("alarms.console");
}

/** What an alarm says: a defect's reading against its limit in the page's language, else the
 * message as raised (the robot's words, or the console's). */
export function alarmMessage(a: AlarmRow): string {
  if (a.kind === "defect" && a.measurement_kind && a.worst_value != null && a.threshold != null) {
    const unit = unitText(a.unit ?? "");
    return t("alarms.defectReading", {
      kind: kindName(a.measurement_kind),
      worst: formatNumber(a.worst_value, 2, unit),
      threshold: formatNumber(a.threshold, 2, unit),
    });
  }
  return a.message;
}

/** `cleared_by` as archives written before the cause became a code have it. */
const OLD_CAUSES: Record<string, string> = { "closed by a later inspection": "defect_closed" };

/**
 * What cleared an alarm (its `cleared_by`) in the page's language: the console's own cause
 * (`defect_closed`, `estop_delivered`), a repair's kind, or the event that ended it
 * (`estop_reset`, `link_restored`, `session_ended`).
 */
export function clearedCause(cause: string | null): string {
  if (!cause) return "—";
  const code = OLD_CAUSES[cause] ?? cause;
  if (code === "repair" || code === "replacement") return repairName(code);
  return translated(`cleared.${code}`) ?? nameOf("event", code);
}

/** The shared alarms still waiting for someone, newest first. */
export function unacknowledged(): AlarmRow[] {
  return [...store.alarms.values()]
    .filter((a) => a.state === "active" && LOUD.has(a.severity))
    .sort((a, b) => b.last_raised_at.localeCompare(a.last_raised_at));
}

/** Acknowledge shared alarms as the signed-in person; the answers update the store at once. */
export async function acknowledgeAlarms(alarms: AlarmRow[], note = ""): Promise<void> {
  for (const alarm of alarms) {
    try {
      store.updateAlarm(await api.post<AlarmRow>(`/api/alarms/${alarm.id}/acknowledge`, { note }));
    } catch (err) {
      // 409: someone else was first; their acknowledgement comes over the live link.
      if (!(err instanceof ApiError && err.status === 409)) throw err;
    }
  }
}

function AlarmBar({ shared, shown }: { shared: AlarmRow[]; shown: Shown[] }) {
  const latest = shown[0];
  const local = store.localAlarms.length > 0;
  const canAcknowledge = shared.length > 0 && may("operator");
  const label = canAcknowledge
    ? t(shown.length > 1 ? "alarms.acknowledgeAll" : "alarms.acknowledge")
    : t(shown.length > 1 ? "alarms.dismissAll" : "alarms.dismiss");
  const act = () => {
    store.dismissLocalAlarms();
    if (canAcknowledge) void acknowledgeAlarms(shared).catch((err) => console.warn("alarms: acknowledge failed", err));
  };
  return (
    <>
      <strong>{`${nameOf("severity", latest.severity).toUpperCase()} ${latest.robot}`}</strong>
      <span>{` ${formatClock(latest.t)} ${latest.what} — ${latest.message}`}</span>
      {shown.length > 1 && <span class="more">{t("alarms.more", { count: shown.length - 1 })}</span>}
      {(canAcknowledge || local) && (
        <button type="button" id="alarm-dismiss" onClick={act}>
          {label}
        </button>
      )}
    </>
  );
}

export function renderAlarms(bar: HTMLElement): void {
  const shared = unacknowledged();
  const shown: Shown[] = [
    ...store.localAlarms.map((e) => ({
      severity: e.data.severity ?? "alarm",
      robot: e.robot_id,
      t: e.t,
      what: nameOf("event", String(e.data.data?.cause ?? e.data.event)),
      message: e.data.message ?? "",
    })),
    ...shared.map((a) => ({
      severity: a.severity,
      robot: alarmSource(a),
      t: a.last_raised_at,
      what: nameOf("event", a.kind),
      message: alarmMessage(a),
    })),
  ].sort(newestFirst);
  bar.hidden = shown.length === 0;
  render(shown.length ? <AlarmBar shared={shared} shown={shown} /> : null, bar);
}

/** Counts by state for the Alarms tab: active and acknowledged ones not yet cleared. */
export function AlarmTally() {
  const live = [...store.alarms.values()].filter((a) => a.state !== "cleared");
  const active = live.filter((a) => a.state === "active").length;
  const acknowledged = live.length - active;
  if (live.length === 0) return null;
  return (
    <>
      {active > 0 && (
        <span class="tally tally-active" data-tally="active" title={t("alarms.state.active")}>
          {active}
        </span>
      )}
      {acknowledged > 0 && (
        <span class="tally tally-acknowledged" data-tally="acknowledged" title={t("alarms.state.acknowledged")}>
          {acknowledged}
        </span>
      )}
    </>
  );
}
