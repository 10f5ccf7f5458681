// The Viser 3D view in an iframe. The backend tells where Viser listens; when that
// is a loopback or wildcard address but the page came from another host (the
// operator's tablet in the vehicle), the page's own host name is used instead.
// The view can be switched off: WebGL without a GPU costs a weak tablet dearly.
import { api } from "../api";
import { h } from "../dom";

const OFF_KEY = "guardrail.sceneOff";

export function viserUrlFor(reported: string, page: Location = window.location): string {
  const url = new URL(reported, page.href);
  const local = ["127.0.0.1", "localhost", "0.0.0.0", "[::1]", "[::]"];
  if (local.includes(url.hostname) && !local.includes(page.hostname)) url.hostname = page.hostname;
  return url.toString();
}

function show(box: HTMLElement, src: string): void {
  const off = localStorage.getItem(OFF_KEY) === "1";
  const toggle = h(
    "button",
    {
      type: "button",
      class: "scene-toggle",
      id: "scene-toggle",
      onclick: () => {
        localStorage.setItem(OFF_KEY, off ? "0" : "1");
        show(box, src);
      },
    },
    off ? "Show 3D view" : "Hide 3D view",
  );
  box.classList.toggle("off", off);
  const frame = h("iframe", { src, title: "3D view of guardrail, robot and leader", id: "viser-frame" });
  box.replaceChildren(
    ...(off ? [] : [frame]),
    toggle,
    h("a", { class: "pop-out", href: src, target: "_blank", rel: "noopener" }, "open 3D view ↗"),
  );
}

export async function mountScene(box: HTMLElement): Promise<void> {
  try {
    const { url } = await api.get<{ url: string | null }>("/api/viser");
    if (!url) throw new Error("the 3D view is disabled on this backend");
    show(box, viserUrlFor(url));
  } catch (err) {
    box.replaceChildren(h("p", { class: "empty" }, `3D view unavailable: ${(err as Error).message}`));
  }
}
