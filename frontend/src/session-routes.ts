// The route (highway, direction, start chainage) of each session, fetched once, so
// odometry can be shown as the road's stake chainage K12+345.6.
import { api } from "./api";
import { routeRefOf, type SessionSummary } from "./backend-types";
import type { RouteRef } from "./contract.gen";

const routes = new Map<string, RouteRef | null>();
const pending = new Set<string>();

/** The session's route if known; starts a fetch (and calls `onLoaded`) if not. */
export function routeOf(sessionId: string | null, onLoaded: () => void): RouteRef | null {
  if (!sessionId) return null;
  if (routes.has(sessionId)) return routes.get(sessionId) ?? null;
  if (!pending.has(sessionId)) {
    pending.add(sessionId);
    api
      .get<SessionSummary>(`/api/sessions/${encodeURIComponent(sessionId)}`)
      .then((s) => routes.set(sessionId, routeRefOf(s.route)))
      .catch(() => routes.set(sessionId, null))
      .finally(() => {
        pending.delete(sessionId);
        onLoaded();
      });
  }
  return null;
}

/** Remember the route of a session this dashboard just started (no round trip). */
export function rememberRoute(sessionId: string, route: RouteRef | null): void {
  routes.set(sessionId, route);
}
