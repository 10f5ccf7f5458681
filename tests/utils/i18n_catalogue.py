"""The dashboard's string catalogues as the browser tests read them: which pieces of the
English one a 中文 page must not show, and the text a page shows (browser tests)."""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["PAGE_TEXT", "catalogue", "english_fragments"]

I18N = Path(__file__).resolve().parents[2] / "frontend" / "src" / "i18n"
ENTRY = re.compile(r'^\s*"([\w.]+)": "((?:[^"\\]|\\.)*)",\s*$', re.M)


def catalogue(name: str) -> dict[str, str]:
    return {k: v.replace('\\"', '"') for k, v in ENTRY.findall((I18N / name).read_text("utf-8"))}


def english_fragments() -> set[str]:
    """Pieces of the English catalogue that no 中文 string contains: words between the
    placeholders, with at least one word of four letters (units and acronyms may stay)."""
    en, zh = catalogue("en.ts"), catalogue("zh.ts")
    assert len(en) > 250 and en.keys() == zh.keys()
    chinese = "\n".join(zh.values())
    pieces = {p.strip() for text in en.values() for p in re.split(r"\{\w+\}", text)}
    return {p for p in pieces if re.search(r"[A-Za-z]{4}", p) and p not in chinese}


# Everything the page shows, and its tooltips and placeholders, less the robots' own words
# (event messages, the robot's text beside a refusal): those are the robot's, in English;
# and less what the backend recorded in its own words (marked lang="en").
PAGE_TEXT = """(selector) => {
  const page = (selector ? document.querySelector(selector) : document.body).cloneNode(true);
  for (const el of page.querySelectorAll('.msg, [lang="en"], script')) el.remove();
  const attributes = [...page.querySelectorAll('[title], [placeholder], [aria-label]')].flatMap(
    (el) => ['title', 'placeholder', 'aria-label'].map((a) => el.getAttribute(a) ?? ''));
  return [page.textContent, selector ? '' : document.title, ...attributes].join('\\n');
}"""
