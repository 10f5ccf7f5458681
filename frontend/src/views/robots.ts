// Robot cards: one per robot, built once and updated in place each frame.
import type { RobotStatus } from "../backend-types";
import { h } from "../dom";
import {
  formatAge,
  formatChainage,
  formatNumber,
  formatPercent,
  humanise,
  routeChainage,
} from "../format";
import { routeOf } from "../session-routes";
import { store } from "../state";

const cards = new Map<string, HTMLElement>();

const FIELDS: Array<[string, string]> = [
  ["chainage", "Chainage"],
  ["speed", "Speed / cmd"],
  ["range", "Range (UWB)"],
  ["distance", "Control dist. / target"],
  ["current", "Motor current"],
  ["battery", "Battery"],
  ["posts", "Posts counted"],
  ["hold", "Hold cause"],
  ["session", "Session"],
  ["seen", "Last frame"],
];

function buildCard(robotId: string): HTMLElement {
  const grid = h("dl", { class: "fields" });
  for (const [key, label] of FIELDS) {
    grid.append(h("dt", {}, label), h("dd", { "data-field": key }, "—"));
  }
  const card = h(
    "article",
    {
      class: "robot-card",
      "data-robot": robotId,
      tabindex: 0,
      onclick: () => store.select(robotId),
      onkeydown: (e: Event) => {
        if ((e as KeyboardEvent).key === "Enter") store.select(robotId);
      },
    },
    h(
      "header",
      {},
      h("span", { class: "link-dot", "data-field": "link", title: "robot link" }),
      h("strong", {}, robotId),
      h("span", { class: "mode", "data-field": "mode" }, "—"),
      h("span", { class: "latch", "data-field": "latch", hidden: true }, "E-STOP LATCHED"),
    ),
    grid,
  );
  return card;
}

function set(card: HTMLElement, key: string, text: string): void {
  const el = card.querySelector<HTMLElement>(`[data-field="${key}"]`);
  if (el && el.textContent !== text) el.textContent = text;
}

function update(card: HTMLElement, robot: RobotStatus, rerender: () => void): void {
  const t = robot.telemetry;
  card.classList.toggle("selected", store.selected === robot.robot_id);
  card.classList.toggle("offline", !robot.connected);
  const dot = card.querySelector<HTMLElement>('[data-field="link"]')!;
  dot.classList.toggle("up", robot.connected);
  dot.title = robot.connected
    ? `connected (boot ${robot.boot_id ?? "?"})`
    : `robot link down${robot.last_error ? `: ${robot.last_error}` : ""}`;
  const mode = card.querySelector<HTMLElement>('[data-field="mode"]')!;
  mode.dataset.mode = t?.mode ?? "unknown";
  set(card, "mode", robot.connected ? humanise(t?.mode) : "link down");
  const latch = card.querySelector<HTMLElement>('[data-field="latch"]')!;
  latch.hidden = !t?.estop_latched;
  card.classList.toggle("estopped", !!t?.estop_latched);
  set(card, "seen", formatAge(store.receivedAt.get(robot.robot_id) ?? robot.last_seen, Date.now()));
  set(card, "session", robot.session_id ?? t?.session_id ?? "none");
  if (!t) return;
  const route = routeOf(t.session_id, rerender);
  const stake = formatChainage(routeChainage(t.chainage_m, route));
  set(card, "chainage", route ? `${route.highway} ${stake}` : stake);
  set(card, "speed", `${formatNumber(t.speed_mps, 2)} / ${formatNumber(t.speed_cmd_mps, 2, "m/s")}`);
  set(card, "range", t.range_m == null ? "LOST" : formatNumber(t.range_m, 1, "m"));
  card.querySelector<HTMLElement>('[data-field="range"]')!.classList.toggle("alert", t.range_m == null);
  const err =
    t.control_distance_m == null ? "" : ` (${formatSigned(t.control_distance_m - t.control_distance_target_m)})`;
  set(
    card,
    "distance",
    `${formatNumber(t.control_distance_m, 1)} / ${formatNumber(t.control_distance_target_m, 1, "m")}${err}`,
  );
  set(card, "current", formatNumber(t.motor_current_a, 1, "A"));
  set(card, "battery", formatPercent(t.battery_soc));
  card.querySelector<HTMLElement>('[data-field="battery"]')!.classList.toggle("low", t.battery_soc < 0.2);
  set(card, "posts", String(t.posts_counted ?? 0));
  set(card, "hold", t.hold_cause ? humanise(t.hold_cause) : "none");
  card.querySelector<HTMLElement>('[data-field="hold"]')!.classList.toggle("alert", !!t.hold_cause);
}

function formatSigned(v: number): string {
  return `${v >= 0 ? "+" : ""}${v.toFixed(1)}`;
}

export function renderRobots(container: HTMLElement): void {
  if (store.robots.size === 0) {
    if (!container.querySelector(".empty")) {
      container.replaceChildren(h("p", { class: "empty" }, "No robot configured on the backend."));
    }
    cards.clear();
    return;
  }
  container.querySelector(".empty")?.remove();
  for (const [id, card] of cards) {
    if (!store.robots.has(id)) {
      card.remove();
      cards.delete(id);
    }
  }
  for (const robot of store.robots.values()) {
    let card = cards.get(robot.robot_id);
    if (!card) {
      card = buildCard(robot.robot_id);
      cards.set(robot.robot_id, card);
      container.append(card);
    }
    update(card, robot, () => store.changed());
  }
}
