// Who is signed in. The browser holds an HttpOnly session cookie the page never
// sees; this module only asks the backend who it is, signs in and out, and tells
// its listeners when that changes (including when a request finds the sign-in
// expired or revoked). Self-contained: the login view is in views/login.ts.
import { api, ApiError, whenUnauthorized } from "./api";

export type Role = "viewer" | "operator" | "admin";
const ROLES: Role[] = ["viewer", "operator", "admin"];

export interface Me {
  name: string;
  role: Role;
  credential: string;
  expires_at: string | null;
}

type Listener = (me: Me | null) => void;
const listeners = new Set<Listener>();
let current: Me | null = null;

function set(me: Me | null): void {
  const changed = me?.name !== current?.name || me?.role !== current?.role;
  current = me;
  if (changed) for (const l of listeners) l(me);
}

export function currentUser(): Me | null {
  return current;
}

/** Whether the signed-in person has `role` or a higher one. */
export function may(role: Role): boolean {
  return current !== null && ROLES.indexOf(current.role) >= ROLES.indexOf(role);
}

/** Call `listener` whenever the signed-in person changes; returns how to stop. */
export function onUserChange(listener: Listener): () => void {
  listeners.add(listener);
  return () => {
    listeners.delete(listener);
  };
}

/** Ask the backend who this browser is; null when nobody is signed in. */
export async function refreshUser(): Promise<Me | null> {
  try {
    set(await api.get<Me>("/api/auth/me"));
  } catch (err) {
    if (!(err instanceof ApiError) || err.status !== 401) throw err;
    set(null);
  }
  return current;
}

export async function signIn(name: string, password: string): Promise<Me> {
  const me = await api.post<Me>("/api/auth/login", { name, password });
  set(me);
  return me;
}

export async function signOut(): Promise<void> {
  try {
    await api.post("/api/auth/logout", {});
  } finally {
    set(null);
  }
}

// Any request answered 401 means the sign-in has lapsed (expired, revoked, disabled).
whenUnauthorized(() => set(null));
