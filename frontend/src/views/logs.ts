// The live event log (newest first, coloured by severity) and the live inspection
// readings (coloured by the backend's verdict against the session's standard).
import { h } from "../dom";
import { formatClock, formatNumber, formatRoadChainage, routeChainage } from "../format";
import { language, nameOf, t } from "../i18n";
import { routeOf } from "../session-routes";
import { store } from "../state";
import { unitText } from "./condition/strip-query";

const SHOWN = 80;
/** Window event asking the archive tab to open a session (detail: session id). */
export const OPEN_SESSION = "guardrail:open-session";

function archiveLink(sessionId: string | null): HTMLElement | null {
  if (!sessionId) return null;
  return h(
    "button",
    {
      type: "button",
      class: "link",
      "data-open-session": sessionId,
      onclick: () => window.dispatchEvent(new CustomEvent(OPEN_SESSION, { detail: sessionId })),
    },
    t("events.openArchive"),
  );
}
let eventsDrawn: unknown = null;
let recordsDrawn: unknown = null;
/** The language and settings they were drawn in: a change redraws them. */
let drawnIn = "";

/** Forget what was drawn (the language or the units changed). */
export function redrawLogs(): void {
  eventsDrawn = recordsDrawn = null;
}

export function renderEvents(list: HTMLElement): void {
  if (store.eventsRevision === eventsDrawn && drawnIn === language()) return;
  eventsDrawn = store.eventsRevision;
  drawnIn = language();
  list.replaceChildren(
    ...store.events.slice(0, SHOWN).map((e) =>
      h(
        "li",
        { class: `sev-${e.data.severity ?? "info"}`, "data-event": e.data.event, title: e.t },
        h("time", {}, formatClock(e.t)),
        h("span", { class: "sev" }, nameOf("severity", e.data.severity ?? "info")),
        h("span", { class: "who" }, e.robot_id),
        h("span", { class: "what" }, nameOf("event", e.data.event)),
        h(
          "span",
          { class: "msg" },
          e.data.message || describe(e.data.data),
          e.data.event === "session_ended" ? archiveLink(e.data.session_id) : null,
        ),
      ),
    ),
  );
  if (store.events.length === 0) list.append(h("li", { class: "empty" }, t("events.none")));
}

function describe(data: Record<string, unknown> | undefined): string {
  if (!data) return "";
  return Object.entries(data)
    .map(([k, v]) => `${k}=${typeof v === "number" ? +v.toFixed(3) : String(v)}`)
    .join(" ");
}

function redraw(): void {
  recordsDrawn = null;
  store.changed();
}

export function renderReadings(body: HTMLElement): void {
  const rows = store.records.filter((r) => r.data.measurement !== "post_detected");
  const head = rows[0];
  if (head === recordsDrawn) return;
  recordsDrawn = head;
  body.replaceChildren(
    ...rows.slice(0, SHOWN).map((r) =>
      h(
        "tr",
        { class: `verdict-${r.verdict ?? "none"}`, "data-measurement": r.data.measurement },
        // Verdict next to the value: on a narrow tablet the table scrolls, not the verdict.
        h(
          "td",
          { title: r.robot_id },
          `${store.robots.size > 1 ? `${r.robot_id} ` : ""}${r.data.post_number == null ? "—" : `#${r.data.post_number}`}`,
        ),
        h("td", {}, nameOf("kind", r.data.measurement)),
        h("td", { class: "num" }, formatNumber(r.data.value, 2, unitText(r.data.unit))),
        h("td", { class: "verdict" }, nameOf("verdict", r.verdict)),
        h("td", {}, formatRoadChainage(routeChainage(r.data.chainage_m, routeOf(r.data.session_id, redraw)))),
        h("td", {}, formatClock(r.t)),
      ),
    ),
  );
  if (rows.length === 0) {
    body.append(h("tr", { class: "empty" }, h("td", { colspan: 6 }, t("readings.none"))));
  }
}
