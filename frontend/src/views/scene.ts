// The Viser 3D view in an iframe, at the URL the backend reports (see urls.ts).
// The view can be switched off: WebGL without a GPU costs a weak tablet dearly.
import { api } from "../api";
import { h } from "../dom";
import { viserUrlFor } from "../urls";

const OFF_KEY = "guardrail.sceneOff";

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
    show(box, viserUrlFor(url, window.location));
  } catch (err) {
    box.replaceChildren(h("p", { class: "empty" }, `3D view unavailable: ${(err as Error).message}`));
  }
}
