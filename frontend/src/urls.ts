// Where the browser reaches the backend's live socket and the Viser view.

type PageLocation = Pick<Location, "protocol" | "host" | "hostname" | "href">;

const LOCAL_HOSTS = ["127.0.0.1", "localhost", "0.0.0.0", "[::1]", "[::]"];

/** `ws://host/api/live` (or `wss:` on an https page) for the page's own origin. */
export function liveUrl(page: PageLocation): string {
  const scheme = page.protocol === "https:" ? "wss:" : "ws:";
  return `${scheme}//${page.host}/api/live`;
}

/**
 * The Viser URL as this browser must use it: a loopback or wildcard host the
 * backend reports is replaced by the page's host when the page itself came from
 * another machine (the operator's tablet in the vehicle).
 */
export function viserUrlFor(reported: string, page: PageLocation): string {
  const url = new URL(reported, page.href);
  if (LOCAL_HOSTS.includes(url.hostname) && !LOCAL_HOSTS.includes(page.hostname)) {
    url.hostname = page.hostname;
  }
  return url.toString();
}
