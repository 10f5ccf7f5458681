"""What a dashboard page shows in its language (browser tests): the English catalogue's
fragments a 中文 page must not show, and the text the dashboard's code wrote, less the words
of people (notes, names) and of robots (their messages, marked ``.msg``)."""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["PAGE_TEXT", "catalogue", "code_text", "english_fragments", "english_words"]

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

_DATA_FIELDS = ("acknowledged", "person", "note", "rule", "sensor", "standard")
_NOT_CODE = ", ".join([".msg", "script"] + [f"[data-field={f}]" for f in _DATA_FIELDS])
_CELLS = "td, th, h2, h3, h4, p, li, option, button, small, span"
_CODE_TEXT = f"""(el) => {{
  const copy = el.cloneNode(true);
  for (const n of copy.querySelectorAll('{_NOT_CODE}')) n.remove();
  for (const n of copy.querySelectorAll('{_CELLS}')) n.append(' ');
  return copy.textContent;
}}"""


def code_text(locator, *data: str) -> str:
    """The text the dashboard's code wrote in ``locator``, each cell apart: without the robots'
    and the console's messages (``.msg``), who acknowledged and their note, a person's name or
    note, a rule's or a standard profile's id, a robot's name for its gauge (``sensor``), and
    the ``data`` given (robot ids, a highway's code)."""
    text = locator.evaluate(_CODE_TEXT)
    for value in data:
        text = text.replace(value, " ")
    return text


PRODUCTS = ("Excel", "Foxglove")
"""Names a 中文 page writes as they are, like acronyms (CSV, PDF, MCAP, UWB)."""


def english_words(text: str) -> list[str]:
    """The words of three letters or more in Latin script but acronyms and product names
    (units are shorter: mm, µm, m/s)."""
    words = re.findall(r"[A-Za-z]{3,}", text)
    return [w for w in words if not w.isupper() and w not in PRODUCTS]
