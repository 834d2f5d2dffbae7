"""`bloom-passage botany`: the article's literature table, measured through the probe. Every
row reads Match on this build but the capitulum's size, an intentional scale that says so;
each failure variant turns its own row (and only that one) away from Match.

    bloom-passage botany --json botany.json
"""

import json

import pytest

from bloom_passage.cli import main
from bloom_passage.diagnostics import botany

ITEMS = (
    "Lamina / capitulum radius",
    "Ray petal count",
    "Capitulum diameter",
    "Distal/basal expansion through bloom",
    "Floret spirals",
    "Tone-mapping coefficients",
    "Sphere tracing distance lower bound",
)


def test_botany_prints_and_writes_the_table(tmp_path, gl_context, capsys):
    out = tmp_path / "botany.json"
    assert main(["botany", "--step-samples", "400", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("botany: 6 of 7 rows Match (Capitulum diameter: Intentional scale (17×))")
    envelope = json.loads(out.read_text())
    assert envelope["command"] == "botany" and envelope["inputs"] == {
        "seed": 1,
        "z": 6.0,
        "step_samples": 400,
        "defines": {},
    }
    data = envelope["results"]
    assert data["matched"] == 6
    rows = {r["item"]: r for r in data["rows"]}
    assert tuple(rows) == ITEMS
    assert {"item", "literature", "ours", "verdict", "note", "figure"} <= set(data["rows"][0])
    for item in ITEMS:
        assert item in printed
    # Measured: 0.686; 21-34, 51% odd; 0.806 m, 17x the 47 mm midpoint; 2.09-2.50;
    # 21 and 34; ACES identical; 0 violations, every claim a bound.
    assert rows["Capitulum diameter"]["verdict"] == "Intentional scale (17×)"
    assert all(rows[item]["verdict"] == "Match" for item in ITEMS if item != "Capitulum diameter")
    assert rows["Floret spirals"]["ours"].startswith("21 and 34, opposed")
    assert rows["Ray petal count"]["figure"]["counts"] == list(range(21, 35))
    assert 2.0 <= rows["Distal/basal expansion through bloom"]["figure"]["min"]
    assert rows["Sphere tracing distance lower bound"]["figure"]["violations"] == 0
    assert rows["Sphere tracing distance lower bound"]["figure"]["samples"] == 400


@pytest.mark.parametrize(
    "define, item, verdict",
    [
        ("BP_SINGLE_FAMILY_FLORETS", "Floret spirals", "Partial"),
        ("BP_EVEN_PETAL_COUNTS", "Ray petal count", "Upper end, even only"),
        ("BP_ARTICLE_RELEASES", "Distal/basal expansion through bloom", "Matches at the start only"),
        ("BP_ESTIMATED_HEAD_STEPS", "Sphere tracing distance lower bound", "Approximation"),
    ],
)
def test_each_variant_breaks_its_row(gl_context, define, item, verdict):
    rows = {r.item: r for r in botany.measure(step_samples=400, defines={define: 1})}
    assert rows[item].verdict == verdict
    others = [r for r in rows.values() if r.item not in (item, "Capitulum diameter")]
    assert all(r.matches for r in others), [(r.item, r.verdict) for r in others if not r.matches]
