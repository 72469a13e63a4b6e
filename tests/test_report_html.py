"""report.html: the page a reviewer reads (issue 13, item 8).

The verdict table comes first; each claim sits beside the figure it rests on;
the rest of report.md is rendered by markdown-it-py (tables as tables); the
page is self-contained and escapes the text it shows; figures not drawn are
left out with their claims still in the table.
"""

from __future__ import annotations

import base64
import re

import pytest

import tenstack.paper.reproduce as rep
from tenstack.paper.report import report_markdown
from tenstack.paper.report_html import FIGURE_CLAIMS, report_html
from tenstack.paper.results import PaperResults

SMALL = rep.Config(grid_points=7, lambdas=6, study_points=(3, 11, 61), samples_per_lambda=3)
#: a stand-in PNG per figure (the page embeds the bytes it is given)
IMAGES = {name: f"png-of-{name}".encode() for name in FIGURE_CLAIMS}


@pytest.fixture(scope="module")
def results() -> PaperResults:
    return rep.compute(SMALL)


@pytest.fixture(scope="module")
def page(results: PaperResults) -> str:
    return report_html(results, report_markdown(results, list(IMAGES)), IMAGES)


def test_the_verdict_table_comes_first(page: str, results: PaperResults) -> None:
    headings = re.findall(r"<h2[^>]*>(.*?)</h2>", page)
    assert headings[0] == "Verdicts of the claims"
    table = page.split("<table class=\"verdicts\">")[1].split("</table>")[0]
    for c in results.claims:
        assert f"({c.id})" in table and f"class=\"{c.verdict}\"" in table


def test_every_claim_sits_beside_its_figure(page: str, results: PaperResults) -> None:
    ids = {c.id for c in results.claims}
    placed = {c for cs in FIGURE_CLAIMS.values() for c in cs}
    assert placed == ids
    for figure, claims in FIGURE_CLAIMS.items():
        section = page.split(f"<section class=\"group\" id=\"{figure}\">")[1].split(
            "</section>")[0]
        assert section.count("<img") == 1
        assert base64.b64encode(IMAGES[figure]).decode() in section
        for c in claims:
            assert f"id=\"claim-{c}\"" in section


def test_the_rest_of_the_report_is_rendered(page: str, results: PaperResults) -> None:
    assert "<h2>Equations</h2>" in page
    assert page.count("<table") >= 5                        # equations, examples, study, ...
    assert "|---|" not in page                               # no Markdown table left raw
    assert "<span class='reproduced'>reproduced</span>" in page
    for e in results.equations:
        assert f"<td>{e.equation}</td>" in page


def test_self_contained_and_escaped(page: str) -> None:
    assert "http://" not in page and "https://" not in page and ".png'" not in page
    assert page.count("src='data:image/png;base64,") == len(IMAGES)
    # the claims' text contains "<=" and quotes: shown, not parsed as markup
    assert "&lt;=" in page and "<= " not in re.sub(r"<[^>]+>", "", page).replace("&lt;", "")


def test_without_figures_the_claims_stay_in_the_table(results: PaperResults) -> None:
    bare = report_html(results, report_markdown(results, []), {})
    assert "<img" not in bare and "<section" not in bare
    for c in results.claims:
        assert f"({c.id})" in bare
