// Shapes of the backend's HTTP and live API (see docs/dashboard.md and the lead's
// BACKEND_API notes). Robot payloads come from the generated contract types.
import type { Ack, Event, InspectionRecord, MotionParams, RouteRef, Telemetry } from "./contract.gen";
import type { AlarmRow } from "./office-types";

export type Verdict = "ok" | "warning" | "fail";

/** The console's advice for the leader's driver (backend/leader_advisory.py). */
export interface LeaderAdvisory {
  hold_kmh: number;
  message: string;
  sustainable_speed_mps: number;
  leader_speed_mps: number;
  excess_m: number;
  raised_at: string;
}

/** Whether frames still come from a robot (backend/link_state.py). */
export type LinkState = "connecting" | "live" | "stale" | "lost";

export interface RobotStatus {
  robot_id: string;
  url: string;
  connected: boolean;
  link_state: LinkState;
  /** Seconds without a frame when the link state last changed. */
  silent_s: number;
  boot_id: string | null;
  last_committed_seq: number;
  telemetry: Telemetry | null;
  last_seen: string | null;
  session_id: string | null;
  /** Why the link to the robot is down, if it is. */
  last_error?: string | null;
  /** Standing advice for the leader's driver; null when there is none. */
  advisory?: LeaderAdvisory | null;
}

export type LiveFrame =
  /** `alarms`: the shared alarms not cleared, newest first. */
  | { type: "snapshot"; robots: RobotStatus[]; alarms?: AlarmRow[]; alarms_next?: number | null }
  /** A shared alarm raised, repeated, acknowledged or cleared (backend/alarm_board.py). */
  | { type: "alarm"; alarm: AlarmRow }
  /** The robots linked now, after an admin added, changed or removed one (backend/fleet.py). */
  | { type: "fleet"; robots: RobotStatus[] }
  | { type: "telemetry"; robot_id: string; t: string; data: Telemetry }
  /** A robot's event, or (`source: "console"`, `seq` 0) one the console raised about it;
   * a console event with a `key` is updated by a later frame with the same key. */
  | { type: "event"; robot_id: string; t: string; seq: number; data: Event; source?: "console"; key?: string }
  | {
      type: "record";
      robot_id: string;
      t: string;
      seq: number;
      data: InspectionRecord;
      verdict: Verdict | null;
    }
  | { type: "advisory"; robot_id: string; advisory: LeaderAdvisory | null }
  | {
      type: "link";
      robot_id: string;
      connected: boolean;
      link_state: LinkState;
      silent_s: number;
      boot_id: string | null;
    };

/** Body of `POST /api/robots/{id}/commands`: a robot command minus its command_id. */
export type CommandBody =
  | {
      type: "start_session";
      scenario?: string;
      standard_profile: "cn" | "us";
      route?: RouteRef;
      params?: MotionParams;
      /** Metres of road chainage between coating stops; absent: the standard profile's. */
      coating_spacing_m?: number;
      /** Simulated robots only: the day the session is held on (the world aged to it). */
      session_date?: string;
    }
  | { type: "pause" | "resume" | "stop" | "reset_estop" }
  | { type: "estop"; reason: string }
  | { type: "set_params"; params: MotionParams };

/** `POST /api/estop`: one entry per robot, its ack or why it was not delivered. */
export interface FleetEStopReply {
  results: { robot_id: string; ack?: Ack; error?: string }[];
}

export interface CommandReply {
  ack: Ack;
  session_id?: string;
}

/** A route as the archive keeps it (`chainage_origin_m` = road chainage at odometry 0). */
export interface ArchiveRoute {
  id: number;
  highway_code: string;
  direction: "up" | "down";
  name: string;
  chainage_origin_m: number;
  length_m: number;
}

/** The archive's route in the contract's terms, for chainage conversion. */
export function routeRefOf(route: ArchiveRoute | null | undefined): RouteRef | null {
  if (!route) return null;
  return {
    highway: route.highway_code,
    direction: route.direction,
    start_chainage_m: route.chainage_origin_m,
    length_m: route.length_m,
  };
}

export interface SessionSummary {
  id: string;
  robot_id: string;
  route: ArchiveRoute | null;
  started_at: string;
  ended_at: string | null;
  status: "running" | "completed" | "stopped" | "aborted" | string;
  /** Why it ended: route_end, operator_stop, estop, fault, robot_restart, or the console's. */
  end_cause: string | null;
  /** Route distance reached from the start, and the road chainage reached (metres). */
  end_distance_m: number | null;
  end_chainage_m: number | null;
  standard_profile: string;
  parameters: Record<string, unknown>;
  measurements: number;
  warnings: number;
  fails: number;
  defects: number;
  unacknowledged_defects: number;
  rejected_records: number;
  /** Events of alarm or fault severity, the robot's and the console's. */
  alarms: number;
  measurements_by_kind: Record<string, number>;
  posts_inspected: number;
  chainage_min_m: number | null;
  chainage_max_m: number | null;
}

export interface MeasurementRow {
  id: number;
  robot_id: string;
  session_id: string;
  seq: number;
  t: string;
  kind: string;
  value: number;
  unit: string;
  chainage_m: number;
  post_number: number | null;
  sensor: string;
  quality: number;
  verdict: Verdict | null;
  rule_id: string | null;
}

export interface PostRow {
  post_number: number;
  chainage_m: number;
  plate_thickness_mm_min: number | null;
  coating_thickness_um_min: number | null;
  centre_height_mm_min: number | null;
  centre_height_mm_max: number | null;
  post_tilt_deg_max_abs: number | null;
  detected: boolean;
  measurements: number;
  defects: number;
  verdict: Verdict | null;
}

/** One asset failing one defect kind, across sessions (GET /api/defects). */
export interface DefectRow {
  id: number;
  asset_id: number;
  asset_kind: "post" | "panel" | string;
  highway_code: string;
  direction: string;
  /** Road chainage of the asset, metres. */
  chainage_m: number;
  kind: string;
  measurement_kind: string;
  rule_id: string;
  severity: "warning" | "fail" | string;
  worst_value: number;
  threshold: number;
  unit: string;
  state: "open" | "acknowledged" | "repaired" | "closed" | string;
  readings: number;
  opened_at?: string;
  /** Times a later fail re-opened it after it had closed. */
  reopened_count?: number;
  closed_at?: string | null;
  repaired_at?: string | null;
  acknowledged_by: string | null;
  acknowledged_at: string | null;
  acknowledged_note: string | null;
}

export interface EventRow {
  t: string;
  seq: number;
  event: string;
  severity: string;
  message: string;
  data: Record<string, unknown>;
}

/** One bucket of the archived 1 Hz telemetry track: min and max of each field. */
export interface TelemetryBucket {
  start: string;
  samples: number;
  minimum: Record<string, number | null>;
  maximum: Record<string, number | null>;
}

/** One robot of `GET /api/fleet/robots`: the deployment's (read-only) or the register's.
 * The token itself is never sent: `token_set` and its last two characters only. */
export interface RegisterEntry {
  robot_id: string;
  url: string;
  source: "deployment" | "register";
  enabled: boolean;
  token_set: boolean;
  token_hint: string | null;
  added_by: string | null;
  added_at: string | null;
  updated_by: string | null;
  updated_at: string | null;
  /** A register entry whose id the deployment also lists: the deployment's is linked. */
  shadowed: boolean;
  linked: boolean;
  connected: boolean;
  link_state: LinkState | null;
}
