// The dashboard's strings in the operator's language. Views call t() while they render,
// so switching the language is one redraw of every view; the hand-built views that are
// drawn once listen with onLanguageChange() and redraw themselves (main.ts wires them).
import { en, type Catalogue, type MessageKey } from "./en.ts";
import { zh } from "./zh.ts";

const CATALOGUES = { en, zh } satisfies Record<string, Catalogue>;
export type Language = keyof typeof CATALOGUES;
export const LANGUAGES = Object.keys(CATALOGUES) as Language[];
export type { MessageKey };

/** Where the chosen language is remembered (the settings view writes it). */
export const LANGUAGE_KEY = "guardrail.language";

let current: Language = "en";
const listeners = new Set<() => void>();

/** The text of `key` in the current language, `{name}` placeholders filled from `params`. */
export function t(key: MessageKey, params: Record<string, string | number> = {}): string {
  // A key built from a robot's value the contract does not list yet shows as the key, not a crash.
  const text: string = CATALOGUES[current][key] ?? key;
  return text.replace(/\{(\w+)\}/g, (whole, name: string) => (name in params ? String(params[name]) : whole));
}

/** The text of a key built from a wire value (`refusal.${code}`), or null when the
 * catalogue has no such key: a robot may send a value this dashboard does not know yet. */
export function translated(key: string, params: Record<string, string | number> = {}): string | null {
  return Object.hasOwn(en, key) ? t(key as MessageKey, params) : null;
}

/** A wire value's name (`event.session_ended`), or the value made readable. */
export function nameOf(group: string, value: string | null | undefined): string {
  if (!value) return "—";
  return translated(`${group}.${value}`) ?? value.replaceAll("_", " ");
}

export function language(): Language {
  return current;
}

/** The BCP 47 locale of the current language, for `Intl` dates and numbers. */
export function locale(): string {
  return current === "zh" ? "zh-CN" : "en-GB";
}

function isLanguage(name: string | null): name is Language {
  return name !== null && Object.hasOwn(CATALOGUES, name);
}

function use(name: string | null): void {
  current = isLanguage(name) ? name : "en";
  document.documentElement.lang = current === "zh" ? "zh-CN" : current;
  translateStatic(document);
  for (const listener of listeners) listener();
}

/** Called after every change of language (this tab's or another's). */
export function onLanguageChange(listener: () => void): void {
  listeners.add(listener);
}

/** Choose the language here; it is remembered in this browser. */
export function setLanguage(name: Language): void {
  localStorage.setItem(LANGUAGE_KEY, name);
  use(name);
}

/** The static page's strings: `data-i18n` (text) and `data-i18n-title` (tooltip) keys. */
export function translateStatic(root: ParentNode): void {
  for (const el of root.querySelectorAll<HTMLElement>("[data-i18n]")) el.textContent = t(el.dataset.i18n as MessageKey);
  for (const el of root.querySelectorAll<HTMLElement>("[data-i18n-title]")) el.title = t(el.dataset.i18nTitle as MessageKey);
}

/**
 * Take the language remembered in this browser, and follow it when another tab changes
 * it; `redraw` is called after every change.
 */
export function adoptStoredLanguage(redraw: () => void): void {
  onLanguageChange(redraw);
  use(localStorage.getItem(LANGUAGE_KEY));
  window.addEventListener("storage", (e) => {
    if (e.key === LANGUAGE_KEY) use(e.newValue);
  });
}
