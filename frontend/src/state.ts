// What the live view knows: one entry per robot, plus rolling logs of events,
// readings and a short telemetry history for the plot. Views subscribe and are
// re-rendered at most once per animation frame.
import type { LiveFrame, RobotStatus, Verdict } from "./backend-types";
import type { Event, InspectionRecord, Telemetry } from "./contract.gen";
import type { LinkState } from "./live";
import type { AlarmRow } from "./office-types";

export interface EventEntry {
  robot_id: string;
  t: string;
  seq: number;
  data: Event;
  /** A console event's key: a later frame with it updates this entry in place. */
  key?: string;
}

export interface RecordEntry {
  robot_id: string;
  t: string;
  seq: number;
  data: InspectionRecord;
  verdict: Verdict | null;
}

export interface Sample {
  tMs: number;
  telemetry: Telemetry;
}

export const MAX_EVENTS = 300;
export const MAX_RECORDS = 300;
/** The live buffer per robot, s: the longest plot window short of a whole session. */
export const HISTORY_S = 1800;

class Store {
  robots = new Map<string, RobotStatus>();
  events: EventEntry[] = [];
  /** Counts every change of `events` (a line added or updated), for views that cache. */
  eventsRevision = 0;
  records: RecordEntry[] = [];
  history = new Map<string, Sample[]>();
  /** When this browser last received a frame of each robot (its own clock, so skew cannot lie). */
  receivedAt = new Map<string, number>();
  /** Whether the backend's snapshot of its robots has come over the current link. */
  fleetKnown = false;
  selected: string | null = null;
  /** The backend's shared alarms by id: the live ones of the snapshot, then every change pushed. */
  alarms = new Map<number, AlarmRow>();
  /** Alarms only this page knows of (an E-STOP the backend never answered): dismissed here. */
  localAlarms: EventEntry[] = [];
  link: LinkState = { state: "connecting", attempt: 1 };
  private listeners = new Set<() => void>();
  private scheduled = false;

  subscribe(listener: () => void): void {
    this.listeners.add(listener);
  }

  changed(): void {
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => {
      this.scheduled = false;
      for (const l of this.listeners) l();
    });
  }

  select(robotId: string): void {
    this.selected = robotId;
    this.changed();
  }

  /** An alarm as the backend now has it (a live frame, or the answer to an acknowledgement). */
  updateAlarm(alarm: AlarmRow): void {
    const known = this.alarms.get(alarm.id);
    if (!known || known.revision <= alarm.revision) this.alarms.set(alarm.id, alarm);
    this.changed();
  }

  raiseLocalAlarm(entry: EventEntry): void {
    this.localAlarms.unshift(entry);
    this.changed();
  }

  dismissLocalAlarms(): void {
    this.localAlarms = [];
    this.changed();
  }

  setLink(link: LinkState): void {
    this.link = link;
    if (link.state !== "live") {
      this.fleetKnown = false;
      for (const r of this.robots.values()) r.connected = false;
    }
    this.changed();
  }

  apply(frame: LiveFrame): void {
    switch (frame.type) {
      case "snapshot":
        this.robots = new Map(frame.robots.map((r) => [r.robot_id, r]));
        this.fleetKnown = true;
        this.alarms = new Map((frame.alarms ?? []).map((a) => [a.id, a]));
        for (const r of frame.robots) if (r.telemetry) this.remember(r.robot_id, r.telemetry);
        break;
      case "fleet": {
        // An admin changed the fleet: robots no longer linked leave the live view.
        this.robots = new Map(frame.robots.map((r) => [r.robot_id, r]));
        for (const id of [...this.history.keys()]) if (!this.robots.has(id)) this.history.delete(id);
        for (const id of [...this.receivedAt.keys()]) if (!this.robots.has(id)) this.receivedAt.delete(id);
        break;
      }
      case "telemetry": {
        const robot = this.ensure(frame.robot_id);
        robot.telemetry = frame.data;
        robot.session_id = frame.data.session_id;
        robot.last_seen = frame.t;
        robot.connected = true;
        this.receivedAt.set(frame.robot_id, Date.now());
        this.remember(frame.robot_id, frame.data);
        break;
      }
      case "link": {
        const robot = this.ensure(frame.robot_id);
        robot.connected = frame.connected;
        robot.link_state = frame.link_state;
        robot.silent_s = frame.silent_s;
        robot.boot_id = frame.boot_id;
        break;
      }
      case "advisory":
        this.ensure(frame.robot_id).advisory = frame.advisory;
        break;
      case "event": {
        // A console event's later frames (a count that grew) update its line, keeping it
        // where it is and dismissed if it was: one alarm per cause, not one per record.
        const known = frame.key ? this.events.find((e) => e.key === frame.key) : undefined;
        if (known) {
          known.data = frame.data;
        } else {
          this.events.unshift({ robot_id: frame.robot_id, t: frame.t, seq: frame.seq, data: frame.data, key: frame.key });
          this.events.length = Math.min(this.events.length, MAX_EVENTS);
        }
        this.eventsRevision += 1;
        break;
      }
      case "alarm":
        this.updateAlarm(frame.alarm);
        return;
      case "record":
        this.records.unshift({
          robot_id: frame.robot_id,
          t: frame.t,
          seq: frame.seq,
          data: frame.data,
          verdict: frame.verdict,
        });
        this.records.length = Math.min(this.records.length, MAX_RECORDS);
        break;
      default:
        console.warn("live: unknown frame type", frame);
        return;
    }
    if (this.selected === null || !this.robots.has(this.selected)) {
      this.selected = this.robots.keys().next().value ?? null;
    }
    this.changed();
  }

  private ensure(robotId: string): RobotStatus {
    let robot = this.robots.get(robotId);
    if (!robot) {
      robot = {
        robot_id: robotId,
        url: "",
        connected: false,
        link_state: "connecting",
        silent_s: 0,
        boot_id: null,
        last_committed_seq: 0,
        telemetry: null,
        last_seen: null,
        session_id: null,
      };
      this.robots.set(robotId, robot);
    }
    return robot;
  }

  private remember(robotId: string, telemetry: Telemetry): void {
    const now = performance.now();
    const samples = this.history.get(robotId) ?? [];
    samples.push({ tMs: now, telemetry });
    const cutoff = now - HISTORY_S * 1000;
    while (samples.length && samples[0].tMs < cutoff) samples.shift();
    this.history.set(robotId, samples);
  }
}

export const store = new Store();
