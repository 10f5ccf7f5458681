// The Viser 3D view in an iframe, at the URL the backend reports (see urls.ts).
// The view can be switched off: WebGL without a GPU costs a weak tablet dearly.
import { api } from "../api";
import { h } from "../dom";
import { language, t } from "../i18n";
import { settings, updateSettings } from "../settings";
import { viserUrlFor } from "../urls";

let shown: (() => void) | null = null;
/** What the view was drawn as: a change of another setting leaves the iframe alone. */
let drawnAs = "";

/** Draw the 3D view again if the language or its on/off setting changed. */
export function redrawScene(): void {
  shown?.();
}

function show(box: HTMLElement, src: string): void {
  shown = () => show(box, src);
  const off = !settings().scene3d;
  if (`${language()} ${off}` === drawnAs) return;
  drawnAs = `${language()} ${off}`;
  const toggle = h(
    "button",
    {
      type: "button",
      class: "scene-toggle",
      id: "scene-toggle",
      onclick: () => {
        updateSettings({ scene3d: off });
        show(box, src);
      },
    },
    t(off ? "scene.show" : "scene.hide"),
  );
  box.classList.toggle("off", off);
  const frame = h("iframe", { src, title: t("scene.frameTitle"), id: "viser-frame" });
  box.replaceChildren(
    ...(off ? [] : [frame]),
    toggle,
    h("a", { class: "pop-out", href: src, target: "_blank", rel: "noopener" }, t("scene.popOut")),
  );
}

/** Why there is no view, worded at every redraw: a change of language rewords it. */
function unavailable(box: HTMLElement, why: () => string): void {
  shown = () => box.replaceChildren(h("p", { class: "empty" }, t("scene.unavailable", { error: why() })));
  shown();
}

export async function mountScene(box: HTMLElement): Promise<void> {
  try {
    const { url } = await api.get<{ url: string | null }>("/api/viser");
    if (!url) return unavailable(box, () => t("scene.disabled"));
    show(box, viserUrlFor(url, window.location));
  } catch (err) {
    const error = (err as Error).message;
    unavailable(box, () => error);
  }
}
