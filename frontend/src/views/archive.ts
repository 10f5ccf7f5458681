// The engineer's archive: sessions, then one session's track, measurements (a Preact
// view, measurements.tsx), per-post table, defects (acknowledge) and events.
import { createElement, render } from "preact";
import { api, query } from "../api";
import {
  routeRefOf,
  type DefectRow,
  type EventRow,
  type PostRow,
  type SessionSummary,
  type TelemetryBucket,
} from "../backend-types";
import type { RouteRef } from "../contract.gen";
import { h } from "../dom";
import { formatClock, formatDateTime, formatNumber, formatRoadChainage, formatUpTo, routeChainage } from "../format";
import { nameOf, t } from "../i18n";
import { exportLinks, failure, heightRange, reportHref, scroll, table, verdictCell } from "./archive-parts";
import { Measurements } from "./measurements";
import { bucketSecondsFor, drawTrack } from "./track";


export class ArchiveView {
  private selected: string | null = null;
  private summaries = new Map<string, SessionSummary>();
  /** The open session's route: records carry odometry, the engineer reads road chainage. */
  private route: RouteRef | null = null;
  private readonly sessionsBox = h("div", { id: "archive-sessions" });
  private readonly detailBox = h("div", { id: "archive-detail" });
  /** Kept across sessions so that Preact unmounts the last session's panel before the next. */
  private readonly measurementsBox = h("div", { id: "archive-measurements" });
  private readonly robotFilter = h("input", { name: "robot_id", size: 10 });
  private loaded = false;

  constructor(private readonly root: HTMLElement) {
    this.frame();
  }

  /** Draw the tab again in the current language: its frame, the sessions, the open session. */
  relabel(): void {
    this.frame();
    if (!this.loaded) return;
    void this.loadSessions().then(() => {
      if (this.selected) void this.openSession(this.selected);
    });
  }

  private frame(): void {
    this.robotFilter.placeholder = t("archive.allRobots");
    this.root.replaceChildren(
      h(
        "section",
        { class: "panel" },
        h(
          "h2",
          {},
          `${t("archive.sessions")} `,
          h(
            "form",
            {
              class: "inline",
              onsubmit: (e: Event) => {
                e.preventDefault();
                void this.loadSessions();
              },
            },
            this.robotFilter,
            h("button", { type: "submit" }, t("archive.refresh")),
          ),
        ),
        this.sessionsBox,
      ),
      this.detailBox,
    );
  }

  /** The newest 50 sessions; with `before`, the next 50 after those shown. */
  async loadSessions(before?: string): Promise<void> {
    this.loaded = true;
    try {
      const res = await api.get<{ data: SessionSummary[]; next: string | null }>(
        `/api/sessions${query({ robot_id: this.robotFilter.value.trim(), limit: 50, before })}`,
      );
      const shown = before ? [...this.summaries.values(), ...res.data] : res.data;
      this.summaries = new Map(shown.map((s) => [s.id, s]));
      const rows = shown.map((s) =>
        h(
          "tr",
          {
            class: s.id === this.selected ? "selected clickable" : "clickable",
            "data-session": s.id,
            onclick: () => void this.openSession(s.id),
          },
          h("td", {}, s.id),
          h("td", {}, s.robot_id),
          h("td", { class: `status-${s.status}`, title: s.end_cause ? nameOf("cause", s.end_cause) : "" }, sessionStatus(s)),
          h("td", {}, formatDateTime(s.started_at)),
          h("td", {}, s.ended_at ? formatClock(s.ended_at) : "—"),
          h("td", {}, s.route ? `${s.route.highway_code} ${nameOf("direction", s.route.direction)} ${formatRoadChainage(s.route.chainage_origin_m)} +${s.route.length_m} m` : "—"),
          h("td", { title: s.standard_profile, "data-field": "standard" }, s.standard_profile),
          h("td", { class: "num" }, s.posts_inspected),
          h("td", { class: "num" }, s.measurements),
          h("td", { class: s.fails ? "num verdict-fail" : s.warnings ? "num verdict-warning" : "num" }, `${s.warnings} / ${s.fails}`),
          h("td", { class: s.unacknowledged_defects ? "num verdict-fail" : "num" }, t("archive.defectsOpen", { total: s.defects, open: s.unacknowledged_defects })),
        ),
      );
      this.sessionsBox.replaceChildren(
        table(
          (["session", "robot", "status", "started", "ended", "route", "standard", "posts", "measurements", "warnFail", "defects"] as const).map(
            (c) => t(`archive.col.${c}`),
          ),
          rows,
          t("archive.noSessions"),
        ),
        ...(res.next
          ? [more(t("archive.newestShown", { n: shown.length }), t("archive.olderSessions"), () => this.loadSessions(res.next ?? undefined))]
          : []),
      );
    } catch (err) {
      this.sessionsBox.replaceChildren(failure(err));
    }
  }

  async openSession(sessionId: string): Promise<void> {
    this.selected = sessionId;
    this.route = routeRefOf(this.summaries.get(sessionId)?.route);
    for (const tr of this.sessionsBox.querySelectorAll<HTMLElement>("tr[data-session]")) {
      tr.classList.toggle("selected", tr.dataset.session === sessionId);
    }
    const posts = h("div", { id: "archive-posts" });
    const defects = h("div", { id: "archive-defects" });
    const events = h("div", { id: "archive-events" });
    const track = h("div", { id: "archive-track", class: "track" });
    this.detailBox.replaceChildren(
      h("section", { class: "panel" }, h("h2", {}, t("archive.trackTitle")), track),
      h("section", { class: "panel" },
        h("h2", {}, t("archive.measurementsTitle"), h("span", { class: "target" }, sessionId), " ",
          h("a", { class: "button", id: "report-link", target: "_blank", rel: "noopener",
            href: reportHref(sessionId, "html") }, t("archive.report")), " ",
          replayButton(sessionId)),
        exportLinks(sessionId),
        this.measurementsBox),
      h("div", { class: "two-col" },
        h("section", { class: "panel" }, h("h2", {}, t("archive.perPost")), posts),
        h("section", { class: "panel" }, h("h2", {}, t("archive.defects")), defects),
      ),
      h("section", { class: "panel" }, h("h2", {}, t("archive.events")), events),
    );
    // Keyed by session: another session's panel starts afresh (filters, pages, errors).
    render(createElement(Measurements, { key: sessionId, sessionId, route: this.route }), this.measurementsBox);
    void this.loadTrack(sessionId, track);
    void this.loadPosts(sessionId, posts);
    void this.loadDefects(sessionId, defects);
    void this.loadEvents(sessionId, events);
  }

  private stake(odometryM: number): string {
    return formatRoadChainage(routeChainage(odometryM, this.route));
  }

  private async loadTrack(sessionId: string, box: HTMLElement): Promise<void> {
    const summary = this.summaries.get(sessionId);
    const startMs = summary ? Date.parse(summary.started_at) : Date.now();
    const endMs = summary?.ended_at ? Date.parse(summary.ended_at) : Date.now();
    const bucketS = bucketSecondsFor(endMs - startMs);
    try {
      const res = await api.get<{ data: TelemetryBucket[] }>(
        `/api/sessions/${encodeURIComponent(sessionId)}/telemetry${query({ bucket_s: bucketS })}`,
      );
      drawTrack(box, res.data, startMs, bucketS);
    } catch (err) {
      box.replaceChildren(failure(err));
    }
  }

  private async loadPosts(sessionId: string, box: HTMLElement): Promise<void> {
    try {
      const res = await api.get<{ data: PostRow[] }>(`/api/sessions/${encodeURIComponent(sessionId)}/posts`);
      box.replaceChildren(
        scroll(table(
          [
            t("readings.post"),
            t("readings.chainage"),
            t("archive.post.plate"),
            t("archive.post.coating"),
            t("archive.post.height"),
            t("archive.post.tilt"),
            t("readings.verdict"),
          ],
          res.data.map((p) =>
            h("tr", { class: `verdict-${p.verdict ?? "none"}` },
              h("td", {}, p.post_number),
              h("td", {}, this.stake(p.chainage_m)),
              h("td", { class: "num" }, formatNumber(p.plate_thickness_mm_min, 2)),
              h("td", { class: "num" }, formatNumber(p.coating_thickness_um_min, 0)),
              h("td", { class: "num" }, heightRange(p.centre_height_mm_min, p.centre_height_mm_max)),
              h("td", { class: "num" }, formatNumber(p.post_tilt_deg_max_abs, 1)),
              verdictCell(p.verdict),
            ),
          ),
          t("archive.noPosts"),
        )),
      );
    } catch (err) {
      box.replaceChildren(failure(err));
    }
  }

  private async loadDefects(sessionId: string, box: HTMLElement): Promise<void> {
    try {
      const res = await api.get<{ data: DefectRow[]; next: number | null }>(
        `/api/defects${query({ session_id: sessionId, limit: 1000 })}`,
      );
      const rows = res.data.map((d) => {
        const ackCell = h("td", { "data-field": "acknowledged" });
        const paint = (row: DefectRow) => {
          if (row.acknowledged_by) {
            ackCell.replaceChildren(`✓ ${row.acknowledged_by ?? ""}`);
          } else {
            ackCell.replaceChildren(
              h("button", {
                type: "button",
                "data-defect": String(row.id),
                onclick: async () => {
                  try {
                    // Acknowledged as the signed-in account, once per defect.
                    paint(await api.post<DefectRow>(`/api/defects/${encodeURIComponent(String(row.id))}/acknowledge`, {}));
                  } catch (err) {
                    ackCell.append(failure(err));
                  }
                },
              }, t("archive.acknowledge")),
            );
          }
        };
        paint(d);
        return h("tr", { class: `severity-${d.severity}` },
          h("td", {}, nameOf("asset", d.asset_kind)),
          h("td", {}, formatRoadChainage(d.chainage_m)),
          h("td", {}, nameOf("defect", d.kind)),
          h("td", {}, nameOf("verdict", d.severity)),
          h("td", { title: d.rule_id }, t("archive.defectDetail", {
            kind: nameOf("kind", d.measurement_kind),
            worst: formatUpTo(d.worst_value, 3),
            limit: formatUpTo(d.threshold, 3),
          })),
          ackCell,
        );
      });
      box.replaceChildren(
        scroll(table(
          [
            t("archive.defect.asset"),
            t("readings.chainage"),
            t("archive.defect.kind"),
            t("archive.defect.severity"),
            t("archive.defect.detail"),
            t("archive.defect.acknowledged"),
          ],
          rows,
          t("archive.noDefects"),
        )),
        ...(res.next !== null ? [h("p", { class: "cut" }, t("archive.defectsCut", { n: rows.length }))] : []),
      );
    } catch (err) {
      box.replaceChildren(failure(err));
    }
  }

  /** The session's events a page at a time: *More events* appends the next page. */
  private async loadEvents(sessionId: string, box: HTMLElement, after?: number): Promise<void> {
    try {
      const res = await api.get<{ data: EventRow[]; next: number | null }>(
        `/api/sessions/${encodeURIComponent(sessionId)}/events${query({ after })}`,
      );
      const rows = res.data.map((e) =>
        h("tr", { class: `sev-${e.severity ?? "info"}` },
          h("td", { title: e.t }, formatClock(e.t)),
          h("td", {}, nameOf("severity", e.severity)),
          h("td", {}, nameOf("event", e.event)),
          h("td", { class: "msg" }, e.message),
        ),
      );
      const body = box.querySelector("tbody");
      if (after !== undefined && body) {
        body.append(...rows);
        box.querySelector(".more")?.remove();
      } else {
        const headers = [t("archive.event.time"), t("archive.defect.severity"), t("archive.events"), t("archive.event.message")];
        box.replaceChildren(scroll(table(headers, rows, t("archive.noEvents"))));
      }
      if (res.next !== null) {
        const shown = box.querySelectorAll("tbody tr").length;
        box.append(more(t("archive.eventsShown", { n: shown }), t("archive.moreEvents"), () => this.loadEvents(sessionId, box, res.next ?? undefined)));
      }
    } catch (err) {
      box.append(failure(err));
    }
  }
}

/** A session's status with why and where it ended: `stopped · operator stop · K1+297.0`. */
function sessionStatus(s: SessionSummary): string {
  const parts = [nameOf("status", s.status)];
  if (s.end_cause) parts.push(nameOf("cause", s.end_cause));
  if (s.end_chainage_m != null) parts.push(formatRoadChainage(s.end_chainage_m));
  return parts.join(" · ");
}

/** A list the API cut: says how much is shown and offers the next page. */
function more(shown: string, label: string, load: () => Promise<void>): HTMLElement {
  return h("p", { class: "more cut" }, `${shown}. `,
    h("button", { type: "button", class: "link", onclick: () => void load() }, t("archive.next", { label })));
}

// Replays the session in the live tab's 3D view (a ghost robot with a time slider there).
function replayButton(sessionId: string): HTMLElement {
  const button = h("button", { type: "button", id: "replay-3d" }, t("archive.replay3d"));
  button.addEventListener("click", () => {
    void api.post(`/api/viser/replay/${encodeURIComponent(sessionId)}`, {}).then(
      () => document.querySelector<HTMLButtonElement>('[data-tab="live"]')?.click(),
      (err: Error) => { button.textContent = `${t("archive.replay3d")}: ${err.message}`; },
    );
  });
  return button;
}
