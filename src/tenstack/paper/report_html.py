"""``report.html``: the reproduction as one self-contained page.

The page a reviewer wants: the verdict table first, then each claim beside
the figure it rests on, then the rest of ``report.md`` (equations, examples,
search, lambda study, contact). The Markdown is rendered by markdown-it-py
(CommonMark with tables), the page laid out by a Jinja2 template
(``templates/report.html.j2``); the figures are inline PNGs (base64), so
the page has no outside reference.
"""

from __future__ import annotations

import base64
import re
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources

from tenstack.paper.report import FIGURE_CAPTIONS
from tenstack.paper.results import Claim, PaperResults

#: The figure each group of claims rests on (figure -> claims), in page order.
#: Fig. 4 carries the lambda study, so every claim on the optimum and its
#: energy; Fig. 3 the stability of the energy examples; Fig. 5 the contact
#: notes; Fig. 1 and Fig. 2 show the model and carry no claim.
FIGURE_CLAIMS: Mapping[str, tuple[str, ...]] = {
    "fig4_lambda": ("i", "iii", "iv", "v", "vi", "vii"),
    "fig3_energy": ("ii",),
    "fig5_contact": (),
    "fig2_singular": (),
    "fig1_stack": (),
}
#: Sections of report.md the page lays out itself (the rest is rendered as is).
_OWN_SECTIONS = ("Verdicts of the claims", "Figures")

_CSS = """body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1200px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
table{border-collapse:collapse;margin:1em 0;font-size:0.85em}
th,td{border:1px solid #ccc;padding:3px 6px;vertical-align:top}th{background:#f3f3f3}
img{max-width:100%}code{background:#f5f5f5;padding:0 3px}a{color:#1f5fa8}
.reproduced{color:#2e7d32;font-weight:bold}.differs{color:#c62828;font-weight:bold}
.partly{color:#b35900;font-weight:bold}
.group{display:flex;gap:1.5em;align-items:flex-start;border-top:1px solid #ddd;
padding-top:1em;margin-top:1em}.group .claims{flex:1 1 45%}
.group figure{flex:1 1 55%;margin:0;position:sticky;top:0.5em}
figcaption{font-size:0.85em;color:#555}article h3{margin:0.6em 0 0.2em}
blockquote{margin:0.2em 0 0.4em 0;padding-left:0.8em;border-left:3px solid #ccc;
color:#555;font-style:italic}.note{font-size:0.9em;color:#444;background:#f7f7f2;
padding:0.3em 0.5em}@media (max-width:800px){.group{display:block}}"""


@dataclass(frozen=True)
class _ClaimView:
    id: str
    section: str
    paper: str
    verdict: str
    why: str
    note: str
    figure: str
    figure_label: str


@dataclass(frozen=True)
class _Group:
    figure: str
    claims: tuple[_ClaimView, ...]
    image: str
    caption: str
    text: str


def _label(figure: str) -> str:
    return "Fig. " + figure[3]


def _markdown(text: str) -> str:
    from markdown_it import MarkdownIt

    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    out = md.render(text)
    return re.sub(r"<strong>(reproduced|differs|partly)</strong>",
                  r"<span class='\1'>\1</span>", out)


def _sections(markdown: str) -> tuple[str, str, dict[str, str]]:
    """(title, text before the first section, sections by heading)."""
    head, *parts = re.split(r"^## ", markdown, flags=re.M)
    title_line, _, intro = head.partition("\n")
    sections = {}
    for part in parts:
        heading, _, text = part.partition("\n")
        sections[heading.strip()] = text
    return title_line.removeprefix("# ").strip(), intro, sections


def report_html(results: PaperResults, markdown: str, images: Mapping[str, bytes]) -> str:
    """The page, from the results, their Markdown report and the PNGs by figure name
    (figures not drawn are left out, with their claims still in the table)."""
    from jinja2 import Environment, select_autoescape
    from markupsafe import Markup

    title, intro, sections = _sections(markdown)
    figure_of = {c: f for f, cs in FIGURE_CLAIMS.items() for c in cs if f in images}

    def view(c: Claim) -> _ClaimView:
        fig = figure_of.get(c.id, "")
        return _ClaimView(c.id, c.section, c.paper, c.verdict, c.why, c.note, fig,
                          _label(fig) if fig else "")

    claims = [view(c) for c in results.claims]
    notes = [c for c in results.claims if c.note]
    groups: list[_Group] = []
    for fig, ids in FIGURE_CLAIMS.items():
        if fig not in images:
            continue
        text = ""
        if fig == "fig5_contact" and notes:
            text = _markdown("Where contact between the bodies changes what a claim means "
                             "(the verdicts are computed without it, as the paper has none):"
                             "\n\n" + "\n".join(f"- ({c.id}) {c.note}" for c in notes))
        groups.append(_Group(fig, tuple(c for c in claims if c.id in ids),
                             base64.b64encode(images[fig]).decode("ascii"),
                             FIGURE_CAPTIONS[fig], Markup(text)))
    body = "".join(f"## {h}\n{t}" for h, t in sections.items() if h not in _OWN_SECTIONS)
    ok = sum(e.verdict == "reproduced" for e in results.equations)
    env = Environment(autoescape=select_autoescape(default=True, default_for_string=True),
                      keep_trailing_newline=True)
    template = env.from_string(resources.files("tenstack.paper").joinpath(
        "templates", "report.html.j2").read_text(encoding="utf-8"))
    return template.render(
        title=title, css=Markup(_CSS), intro=Markup(_markdown(intro)), claims=claims,
        groups=groups, body=Markup(_markdown(body)),
        equations_summary=f"Equations (1)-(13): {ok} of {len(results.equations)} "
                          "reproduced (table below).")


__all__ = ["FIGURE_CLAIMS", "report_html"]
