// The operator token: typed once into the login box or passed as `#token=...` in
// the URL the demo prints. Kept in sessionStorage only (gone with the tab), and the
// fragment is removed from the address bar at once so it is not shared by accident.

const KEY = "guardrail.operatorToken";
type Listener = (token: string | null) => void;
const listeners = new Set<Listener>();

export function getToken(): string | null {
  return sessionStorage.getItem(KEY);
}

export function setToken(token: string | null): void {
  const clean = token?.trim() || null;
  if (clean) sessionStorage.setItem(KEY, clean);
  else sessionStorage.removeItem(KEY);
  for (const l of listeners) l(clean);
}

export function onTokenChange(listener: Listener): void {
  listeners.add(listener);
}

/** Take `#token=...` from the URL, if present, and strip it from the address bar. */
export function adoptTokenFromFragment(loc: Location = window.location): void {
  const params = new URLSearchParams(loc.hash.replace(/^#/, ""));
  const token = params.get("token");
  if (!token) return;
  setToken(token);
  params.delete("token");
  const rest = params.toString();
  history.replaceState(null, "", `${loc.pathname}${loc.search}${rest ? `#${rest}` : ""}`);
}
