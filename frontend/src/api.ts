// HTTP client of the backend: the browser sends the session cookie itself (same
// origin); this turns FastAPI's {"detail": ...} answers into errors a person can
// read, and tells auth.ts when an answer says the sign-in has lapsed.
import type { CommandBody, CommandReply } from "./backend-types";
import { t } from "./i18n";

let onUnauthorized: (() => void) | null = null;

/** Called on every 401 except the sign-in's own (a wrong password is not a lapse). */
export function whenUnauthorized(handler: () => void): void {
  onUnauthorized = handler;
}

export class ApiError extends Error {
  constructor(
    readonly status: number,
    message: string,
  ) {
    super(message);
  }
}

function detailText(detail: unknown): string {
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) {
    // FastAPI validation errors: [{loc: [...], msg}]
    return detail
      .map((d) => {
        const loc = Array.isArray(d?.loc) ? d.loc.filter((p: unknown) => p !== "body").join(".") : "";
        return loc ? `${loc}: ${d?.msg ?? ""}` : String(d?.msg ?? JSON.stringify(d));
      })
      .join("; ");
  }
  return JSON.stringify(detail);
}

/**
 * Every request gives up after this long. A browser opens only a few connections
 * per host; hung requests must not hold them, or an E-STOP would queue behind them.
 */
export const REQUEST_TIMEOUT_MS = 8000;

async function request<T>(method: string, path: string, body?: unknown): Promise<T> {
  const headers: Record<string, string> = { Accept: "application/json" };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  let response: Response;
  try {
    response = await fetch(path, {
      method,
      headers,
      body: body === undefined ? undefined : JSON.stringify(body),
      signal: AbortSignal.timeout(REQUEST_TIMEOUT_MS),
    });
  } catch (err) {
    const e = err as Error;
    if (e.name === "TimeoutError") {
      throw new ApiError(0, t("error.noAnswer", { seconds: REQUEST_TIMEOUT_MS / 1000 }));
    }
    throw new ApiError(0, t("error.unreachable", { error: e.message }));
  }
  const text = await response.text();
  let parsed: unknown = null;
  try {
    parsed = text ? JSON.parse(text) : null;
  } catch {
    parsed = text;
  }
  if (!response.ok) {
    const detail =
      parsed && typeof parsed === "object" && "detail" in parsed
        ? detailText((parsed as { detail: unknown }).detail)
        : String(parsed || response.statusText);
    if (response.status === 401 && path !== "/api/auth/login") onUnauthorized?.();
    throw new ApiError(response.status, `${response.status}: ${detail}`);
  }
  return parsed as T;
}

export const api = {
  get: <T>(path: string) => request<T>("GET", path),
  post: <T>(path: string, body: unknown) => request<T>("POST", path, body),
  patch: <T>(path: string, body: unknown) => request<T>("PATCH", path, body),
  delete: <T>(path: string) => request<T>("DELETE", path),
  command: (robotId: string, body: CommandBody) =>
    request<CommandReply>("POST", `/api/robots/${encodeURIComponent(robotId)}/commands`, body),
};

/** `?a=1&b=2` from the non-empty entries of an object. */
export function query(params: Record<string, string | number | null | undefined>): string {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) {
    if (v !== null && v !== undefined && `${v}` !== "") q.set(k, `${v}`);
  }
  const s = q.toString();
  return s ? `?${s}` : "";
}
