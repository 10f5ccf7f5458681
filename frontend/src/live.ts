// The live WebSocket (`WS /api/live`): reconnects with backoff for as long as the
// page is open, and reports its link state so the operator knows whether what the
// screen shows is current.
import { backoffDelayMs } from "./backoff";
import type { LiveFrame } from "./backend-types";
import { t } from "./i18n";

export type LinkState =
  | { state: "connecting"; attempt: number }
  | { state: "live"; since: number }
  | { state: "waiting"; attempt: number; retryAt: number; reason: string };

export class LiveSocket {
  private socket: WebSocket | null = null;
  private attempt = 0;
  private timer: number | undefined;
  private closed = false;

  constructor(
    private readonly url: string,
    private readonly onFrame: (frame: LiveFrame) => void,
    private readonly onLink: (link: LinkState) => void,
  ) {}

  start(): void {
    this.closed = false;
    this.connect();
  }

  stop(): void {
    this.closed = true;
    window.clearTimeout(this.timer);
    this.socket?.close();
  }

  private connect(): void {
    this.attempt += 1;
    this.onLink({ state: "connecting", attempt: this.attempt });
    const ws = new WebSocket(this.url);
    this.socket = ws;
    ws.onopen = () => {
      this.attempt = 0;
      this.onLink({ state: "live", since: Date.now() });
    };
    ws.onmessage = (msg) => {
      let frame: LiveFrame;
      try {
        frame = JSON.parse(msg.data as string) as LiveFrame;
      } catch {
        console.warn("live: dropped a frame that is not JSON", msg.data);
        return;
      }
      this.onFrame(frame);
    };
    ws.onclose = (ev) => {
      if (this.socket !== ws || this.closed) return;
      this.socket = null;
      const attempt = Math.max(1, this.attempt);
      const delay = backoffDelayMs(attempt);
      const reason = ev.reason || (ev.code === 1006 ? t("link.connectionLost") : t("link.closed", { code: ev.code }));
      this.onLink({ state: "waiting", attempt, retryAt: Date.now() + delay, reason });
      this.timer = window.setTimeout(() => this.connect(), delay);
    };
  }
}
