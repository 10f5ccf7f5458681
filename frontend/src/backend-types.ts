// Shapes of the backend's HTTP and live API (see docs/dashboard.md and the lead's
// BACKEND_API notes). Robot payloads come from the generated contract types.
import type { Ack, Event, InspectionRecord, RouteRef, Telemetry } from "./contract.gen";

export type Verdict = "ok" | "warning" | "fail";

export interface RobotStatus {
  robot_id: string;
  url: string;
  connected: boolean;
  boot_id: string | null;
  last_committed_seq: number;
  telemetry: Telemetry | null;
  last_seen: string | null;
  session_id: string | null;
}

export type LiveFrame =
  | { type: "snapshot"; robots: RobotStatus[] }
  | { type: "telemetry"; robot_id: string; t: string; data: Telemetry }
  | { type: "event"; robot_id: string; t: string; seq: number; data: Event }
  | {
      type: "record";
      robot_id: string;
      t: string;
      seq: number;
      data: InspectionRecord;
      verdict: Verdict | null;
    }
  | { type: "link"; robot_id: string; connected: boolean; boot_id: string | null };

/** Body of `POST /api/robots/{id}/commands`: a robot command minus its command_id. */
export type CommandBody =
  | {
      type: "start_session";
      scenario?: string;
      standard_profile: "cn" | "us";
      route?: RouteRef;
    }
  | { type: "pause" | "resume" | "stop" | "reset_estop" }
  | { type: "estop"; reason: string };

export interface CommandReply {
  ack: Ack;
  session_id?: string;
}

export interface SessionSummary {
  session_id: string;
  robot_id: string;
  status: "running" | "completed" | "aborted";
  started_at: string;
  ended_at: string | null;
  standard_profile: string;
  route: RouteRef | null;
  measurement_count: number;
  defect_count: number;
  posts_counted: number;
}

export interface MeasurementRow {
  measurement: string;
  value: number;
  unit: string;
  chainage_m: number;
  post_number: number | null;
  sensor: string;
  quality: number;
  verdict?: Verdict | null;
  t?: string;
  [key: string]: unknown;
}

export interface PostRow {
  post_number: number;
  chainage_m: number;
  plate_thickness_mm: number | null;
  coating_thickness_um: number | null;
  centre_height_mm: number | null;
  post_tilt_deg: number | null;
  verdict: Verdict | null;
}

export interface DefectRow {
  id: number | string;
  session_id: string;
  kind: string;
  severity: string;
  post_number?: number | null;
  chainage_m?: number | null;
  value?: number | null;
  unit?: string | null;
  message?: string;
  acknowledged?: boolean;
  acknowledged_by?: string | null;
  [key: string]: unknown;
}
