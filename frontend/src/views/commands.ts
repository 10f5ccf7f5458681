// Command panel of the selected robot, and the E-STOP that is always on screen.
// Every button shows the robot's ack: accepted, or refused with its reason.
import { api, ApiError } from "../api";
import type { CommandBody, FleetEStopReply } from "../backend-types";
import type { Ack, MotionParams } from "../contract.gen";
import { h } from "../dom";
import { parseChainage, parseCoatingSpacing, parseSessionDate } from "../format";
import { nameOf, t, translated, type MessageKey } from "../i18n";
import { rememberRoute } from "../session-routes";
import { store } from "../state";

type AckKind = "accepted" | "refused" | "error" | "pending";

/** An answer shown under Commands, worded when drawn: a change of language rewords it. */
interface AckLine {
  kind: AckKind;
  text: () => string;
  /** The robot's own words, shown beside a refusal told in the page's language. */
  robotSays?: () => string | null;
  code?: string | null;
  loud: boolean;
}

const SHOWN_ACKS = 6;
const ackLines: AckLine[] = [];
let ackBox: HTMLElement | null = null;

function drawAcks(): void {
  ackBox?.replaceChildren(
    ...ackLines.map((a) => {
      const said = a.robotSays?.() ?? null;
      return h(
        "div",
        {
          class: `ack ack-${a.kind}${a.loud ? " ack-loud" : ""}`,
          "data-ack": a.kind,
          ...(a.code ? { "data-reason-code": a.code } : {}),
        },
        a.text(),
        said ? h("span", { class: "robot-reason", lang: "en" }, t("ack.robotSays", { reason: said })) : null,
      );
    }),
  );
}

function showAck(kind: AckKind, text: () => string, loud = false, refusal?: Pick<AckLine, "robotSays" | "code">): void {
  ackLines.unshift({ kind, text, loud, ...refusal });
  ackLines.length = Math.min(ackLines.length, SHOWN_ACKS);
  drawAcks();
}

/** Redraw the answers in the current language (main.ts calls this on a change). */
export const relabelAcks = drawAcks;

function commandLabel(robotId: string, type: string): string {
  return `${robotId} ${nameOf("command", type)}`;
}

/** The robot's reason without the "<type> refused: " it may start with. */
function robotReason(ack: Ack): string | null {
  return ack.reason ? ack.reason.replace(new RegExp(`^${ack.type} refused: `), "") : null;
}

/** Send one command and report its outcome under Commands; never throws. */
export async function sendCommand(robotId: string, body: CommandBody): Promise<void> {
  const label = () => commandLabel(robotId, body.type);
  try {
    const reply = await api.command(robotId, body);
    const { ack } = reply;
    if (ack.status === "accepted") {
      const session = reply.session_id;
      showAck("accepted", () =>
        session ? t("ack.acceptedSession", { label: label(), session }) : t("ack.accepted", { label: label() }),
      );
      if (reply.session_id && body.type === "start_session") {
        rememberRoute(reply.session_id, body.route ?? null);
      }
    } else {
      const said = robotReason(ack);
      // In the page's language from the code; a code unknown here: the robot's words.
      const told = () => (ack.reason_code && translated(`refusal.${ack.reason_code}`)) || said || t("ack.noReason");
      showAck("refused", () => t("ack.refused", { label: label(), reason: told() }), false, {
        code: ack.reason_code ?? null,
        // Beside the translation, unless the translation is the robot's own sentence.
        robotSays: () => (said && said !== told() ? said : null),
      });
    }
  } catch (err) {
    const message = err instanceof ApiError ? err.message : String(err);
    showAck("error", () => t("ack.notDelivered", { label: label(), message }), body.type === "estop");
    if (body.type === "estop") alarmEstopNotDelivered(robotId, err, message);
  }
}

/**
 * An E-STOP that did not reach a robot is an alarm: the robot may still be moving. A 502
 * is the backend saying the robot did not answer, and the backend raises that alarm on
 * every dashboard's live link as a shared alarm; anything else (the backend down, no answer
 * in time) only this page knows of, so it raises the alarm itself, in this page alone.
 */
function alarmEstopNotDelivered(robotId: string, err: unknown, message: string): void {
  if (err instanceof ApiError && err.status === 502 && store.link.state === "live") return;
  store.raiseLocalAlarm({
    robot_id: robotId,
    t: new Date().toISOString(),
    seq: 0,
    data: {
      session_id: store.robots.get(robotId)?.session_id ?? null,
      event: "alarm",
      severity: "alarm",
      message: t("alarm.estopNotDelivered", { robot: robotId, message }),
      data: { cause: "estop_not_delivered", error: message },
    },
  });
}

function positive(text: string): number {
  const value = Number(text);
  if (!Number.isFinite(value) || value <= 0) throw new RangeError(t("commands.positive", { text }));
  return value;
}

function field(label: MessageKey, input: HTMLElement): HTMLElement {
  return h("label", {}, h("span", {}, t(label)), input);
}

export function buildCommandPanel(container: HTMLElement): void {
  const acks = h("div", { class: "acks", id: "command-acks", "aria-live": "polite" });
  ackBox = acks;
  const scenario = h("input", { name: "scenario", value: "demo", size: 10 });
  const highway = h("input", { name: "highway", value: "G30", size: 6 });
  const direction = h(
    "select",
    { name: "direction" },
    h("option", { value: "up" }, t("commands.up")),
    h("option", { value: "down" }, t("commands.down")),
  );
  const start = h("input", { name: "start_chainage", value: "K12+000.0", size: 10 });
  const length = h("input", { name: "length_m", type: "number", value: 400, min: 1, step: 1, style: "width:6em" });
  const profile = h(
    "select",
    { name: "standard_profile" },
    h("option", { value: "cn" }, t("commands.profileCn")),
    h("option", { value: "us" }, t("commands.profileUs")),
  );
  const coating = h("input", {
    name: "coating_spacing_m",
    type: "number",
    step: "any",
    min: 2,
    placeholder: t("commands.coatingDefault"),
    title: t("commands.coatingTitle"),
    style: "width:6em",
  });

  const sessionDate = h("input", {
    name: "session_date",
    type: "date",
    title: t("commands.sessionDateTitle"),
  });

  const target_m = h("input", { name: "target_distance_m", type: "number", step: "any", placeholder: "25", style: "width:6em" });
  const vmax = h("input", { name: "speed_max_mps", type: "number", step: "any", placeholder: "1.0", style: "width:6em" });
  /** The motion parameters filled in, or null when none is. */
  const params = (): MotionParams | null => {
    const out: MotionParams = {};
    if (target_m.value.trim()) out.target_distance_m = Number(target_m.value);
    if (vmax.value.trim()) out.speed_max_mps = Number(vmax.value);
    return Object.keys(out).length ? out : null;
  };

  const target = () => store.selected;
  const run = (body: () => CommandBody) => () => {
    const robotId = target();
    if (!robotId) {
      showAck("error", () => t("commands.noRobot"));
      return;
    }
    let built: CommandBody;
    try {
      built = body();
    } catch (err) {
      const message = (err as Error).message;
      showAck("error", () => message);
      return;
    }
    void sendCommand(robotId, built);
  };

  const form = h(
    "form",
    {
      class: "start-form",
      onsubmit: (e: Event) => {
        e.preventDefault();
        run(() => {
          const given = params();
          const spacing = parseCoatingSpacing(coating.value);
          const day = parseSessionDate(sessionDate.value);
          return {
            type: "start_session",
            scenario: scenario.value.trim() || undefined,
            standard_profile: profile.value as "cn" | "us",
            route: {
              highway: highway.value.trim(),
              direction: direction.value as "up" | "down",
              start_chainage_m: parseChainage(start.value),
              length_m: positive(length.value),
            },
            ...(given ? { params: given } : {}),
            ...(spacing !== null ? { coating_spacing_m: spacing } : {}),
            ...(day !== null ? { session_date: day } : {}),
          };
        })();
      },
    },
    field("commands.scenario", scenario),
    field("commands.highway", highway),
    field("commands.direction", direction),
    field("commands.start", start),
    field("commands.length", length),
    field("commands.standard", profile),
    field("commands.coating", coating),
    field("commands.sessionDate", sessionDate),
    h("button", { type: "submit", class: "primary", "data-command": "start_session" }, t("commands.startSession")),
  );

  const button = (type: "pause" | "resume" | "stop" | "reset_estop", text: MessageKey) =>
    h("button", { type: "button", "data-command": type, onclick: run(() => ({ type })) }, t(text));

  const tuning = h(
    "details",
    { class: "tuning" },
    h("summary", {}, t("commands.tuning")),
    h(
      "form",
      {
        class: "start-form",
        onsubmit: (e: Event) => {
          e.preventDefault();
          run(() => {
            const given = params();
            if (!given) throw new RangeError(t("commands.needParam"));
            return { type: "set_params", params: given };
          })();
        },
      },
      field("commands.targetDistance", target_m),
      field("commands.maxSpeed", vmax),
      h("button", { type: "submit", "data-command": "set_params" }, t("commands.apply")),
    ),
  );

  container.replaceChildren(
    h("h2", {}, `${t("commands.title")} `, h("span", { class: "target", id: "command-target" }, "")),
    form,
    tuning,
    h(
      "div",
      { class: "button-row" },
      button("pause", "commands.pause"),
      button("resume", "commands.resume"),
      button("stop", "commands.stop"),
      button("reset_estop", "commands.resetEstop"),
    ),
    acks,
  );
  drawAcks();
}

export function renderCommandTarget(): void {
  const el = document.getElementById("command-target");
  if (el) el.textContent = store.selected ? t("commands.target", { robot: store.selected }) : t("commands.noTarget");
}

/** The big E-STOP: never disabled; stops every robot this console commands, in parallel. */
export function buildEstop(button: HTMLButtonElement): void {
  button.addEventListener("click", () => void estopAll());
}

const ESTOP_REASON = "operator E-STOP (dashboard)";

async function estopAll(): Promise<void> {
  const robots = [...store.robots.keys()];
  if (robots.length > 0) {
    for (const id of robots) void sendCommand(id, { type: "estop", reason: ESTOP_REASON });
    return;
  }
  // The page does not know the fleet (just opened, at the sign-in form, the live
  // link down): the backend stops every robot it commands instead of none.
  try {
    const { results } = await api.post<FleetEStopReply>("/api/estop", { reason: ESTOP_REASON });
    if (results.length === 0) showAck("error", () => t("ack.estopNoRobot"));
    for (const r of results) {
      const status = r.ack?.status;
      if (status) {
        showAck(status, () => t("ack.estopAnswer", { robot: r.robot_id, status: t(`ack.status.${status}`) }));
      } else {
        const why = r.error ?? t("ack.noAnswer");
        showAck("error", () => t("ack.estopNotDelivered", { robot: r.robot_id, why }), true);
        // The backend raised this alarm on the live link; a page without one raises it here.
        if (store.link.state !== "live") alarmEstopNotDelivered(r.robot_id, null, why);
      }
    }
  } catch (err) {
    const message = err instanceof ApiError ? err.message : String(err);
    showAck("error", () => t("ack.estopFailed", { message }), true);
    alarmEstopNotDelivered(t("ack.everyRobot"), err, message);
  }
}
