// The Viser 3D view in an iframe. The backend tells where Viser listens; when that
// is a loopback or wildcard address but the page came from another host (the
// operator's tablet in the vehicle), the page's own host name is used instead.
import { api } from "../api";
import { h } from "../dom";

export function viserUrlFor(reported: string, page: Location = window.location): string {
  const url = new URL(reported, page.href);
  const local = ["127.0.0.1", "localhost", "0.0.0.0", "[::1]", "[::]"];
  if (local.includes(url.hostname) && !local.includes(page.hostname)) url.hostname = page.hostname;
  return url.toString();
}

export async function mountScene(box: HTMLElement): Promise<void> {
  try {
    const { url } = await api.get<{ url: string | null }>("/api/viser");
    if (!url) throw new Error("the 3D view is disabled on this backend");
    const src = viserUrlFor(url);
    box.replaceChildren(
      h("iframe", { src, title: "3D view of guardrail, robot and leader", id: "viser-frame" }),
      h("a", { class: "pop-out", href: src, target: "_blank", rel: "noopener" }, "open 3D view ↗"),
    );
  } catch (err) {
    box.replaceChildren(h("p", { class: "empty" }, `3D view unavailable: ${(err as Error).message}`));
  }
}
