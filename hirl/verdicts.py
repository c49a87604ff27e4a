"""What a reader sees of the claims ledger: a verdict box per chapter, the preface scorecard.

Both are MyST Markdown built from ``claims.json`` (``hirl.claims``), glued by the
executed notebook and shown with the ``{glue:md}`` directive (``:format: myst``).
Verdicts are coloured by sphinx-design badges; each claim links to what decides
it (the figure the chapter recorded with the claim) or, in the scorecard, to the
chapters that test it.
"""

from __future__ import annotations

from .claims import CLAIMS, INCONCLUSIVE, NOT_TESTED, VERDICTS, load_claims

__all__ = ["badge", "verdict_box", "glue_verdict_box", "scorecard_table", "BADGES"]

#: sphinx-design badge role of each verdict.
BADGES = {"reproduced": "bdg-success", "partly": "bdg-warning", "not reproduced": "bdg-danger",
          INCONCLUSIVE: "bdg-secondary", NOT_TESTED: "bdg-light"}
assert set(BADGES) == set(VERDICTS) | {NOT_TESTED}


def _cell(text) -> str:
    """Text safe inside one cell of a Markdown table, on one line."""
    return " ".join(str(text).split()).replace("|", "\\|")


def badge(verdict: str) -> str:
    """The coloured badge of a verdict, as a MyST role."""
    if verdict not in BADGES:
        raise ValueError(f"unknown verdict {verdict!r}; verdicts are {sorted(BADGES)}")
    return f"{{{BADGES[verdict]}}}`{verdict}`"


def _reason(entry: dict) -> str:
    if entry.get("verdict") == INCONCLUSIVE and entry.get("inconclusive_because"):
        return "precondition failed: " + "; ".join(entry["inconclusive_because"]) + ". " + (entry.get("measured") or "")
    return entry.get("measured") or ""


def verdict_box(chapter: str, entries: list[dict] | None = None) -> str:
    """A box with each claim ``chapter`` recorded: its verdict, the measured reason, a link.

    ``entries`` defaults to ``claims.json`` of the results dir. A chapter that
    recorded no claim gets a box that says so (a missing box would hide it).
    """
    if not isinstance(chapter, str) or not chapter:
        raise TypeError(f"chapter must be a chapter name such as 'parking', got {chapter!r}")
    entries = load_claims() if entries is None else entries
    mine = [e for e in entries if e.get("chapter") == chapter and e.get("verdict") != NOT_TESTED]
    lines = ["```{admonition} The paper's claims tested in this chapter", ":class: verdict-box", ""]
    if not mine:
        lines.append("This chapter recorded no verdict in this build.")
    else:
        lines += ["| claim | verdict | measured |", "| --- | --- | --- |"]
        for e in mine:
            name = e["id"] + (f" ({e['scope']})" if e.get("scope") else "")
            link = f"{{ref}}`{name} <{e['figure']}>`" if e.get("figure") else name
            lines.append(f"| {link}: {_cell(CLAIMS.get(e['id'], e.get('claim', '')))} "
                         f"| {badge(e['verdict'])} | {_cell(_reason(e))} |")
        lines += ["", "Each verdict is computed by the rule stated beside it below, from the "
                  "numbers of this build (`_build/results/claims.json`)."]
    lines.append("```")
    return "\n".join(lines)


def glue_verdict_box(chapter: str, name: str = "verdict_box"):
    """Glue ``verdict_box(chapter)`` as Markdown; show it with ``{glue:md}`` at the chapter's top."""
    from IPython.display import Markdown

    from .book import glue

    md = verdict_box(chapter)
    glue(name, Markdown(md), display=False)
    return md


def scorecard_table(rows: list[dict], show_untested: bool = True) -> str:
    """The preface's table: each claim, its coloured overall verdict, links to its chapters.

    ``rows`` are ``hirl.summary.ledger`` rows ({"id", "claim", "verdict", "entries"}).
    """
    lines = ["| claim | verdict | statement | tested in |", "| --- | --- | --- | --- |"]
    for r in rows:
        if not show_untested and r["verdict"] == NOT_TESTED:
            continue
        chapters = list(dict.fromkeys(e["chapter"] for e in r.get("entries", []) if e.get("chapter")))
        where = ", ".join(f"{{doc}}`{c}`" for c in chapters) or "—"
        lines.append(f"| {r['id']} | {badge(r['verdict'])} | {_cell(r['claim'])} | {where} |")
    return "\n".join(lines)
