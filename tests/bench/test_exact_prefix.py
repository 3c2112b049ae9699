"""GeoGP() gives any corpus shape back from its exact, moved prefix (issue: exact on any shape).

Measured over the whole corpus at f = 0.3 / 0.5 / 0.7 (``python -m experiments.corpus_check``):
median 0.015 %, 228 of 231 cases within 2 %, 229 of 231 stops within 3 % of the path length.
Here one fraction per shape, and the long kind left to the app, keep the suite short; the
bounds leave room for 1 in 20 misses.
"""

from p2a import GeoGP, ProcrustesReplay
from p2a.bench.exact_prefix import exact_prefix_rows, summarise
from p2a.datasets.corpus import corpus


def test_geogp_default_is_exact_on_the_corpus():
    shapes = [c for c in corpus() if c.kind != "long"]
    rows = exact_prefix_rows(GeoGP, shapes, fractions=[0.5])
    s = summarise(rows)
    assert s["cases"] >= 60
    assert s["median_shape_error"] <= 0.005
    assert s["within_2pct"] >= 0.95 * s["cases"]
    assert s["stop_within_3pct"] >= 0.95 * s["cases"]
    assert all(r["steps"] > 0 for r in rows)


def test_exact_prefix_rows_flag_a_wrong_model():
    """The study can fail: a replay of the wrong demonstration is far off."""
    other = corpus(kinds="spiral")[0].points

    class WrongReplay(ProcrustesReplay):
        def fit(self, demo):
            return super().fit(other)

    rows = exact_prefix_rows(WrongReplay, corpus(kinds="cornered")[:2], fractions=[0.5])
    assert summarise(rows)["median_shape_error"] > 0.02


def test_geogp_default_is_exact_on_corpus_prompts_drawn_at_another_pace():
    """The corpus redrawn at half and twice the pace (``python -m experiments.corpus_check
    rate=0.5`` / ``rate=2``): GeoGP() still gives the shape back; with the tempo prior of
    1.5× alone (the default before its tempo range) almost every case failed."""
    shapes = [c for c in corpus() if c.kind in ("closed", "spiral", "random_smooth", "cornered")][::2]
    narrow = {"name": "procrustes", "pace_range": 1.5, "pace_weight": 0.3}
    for rate in (0.5, 2.0):
        s = summarise(exact_prefix_rows(GeoGP, shapes, fractions=[0.5], rate=rate))
        assert s["cases"] >= 15
        assert s["median_shape_error"] <= 0.005 and s["within_2pct"] >= 0.9 * s["cases"], s
        old = summarise(exact_prefix_rows(lambda: GeoGP(alignment=narrow), shapes,
                                          fractions=[0.5], rate=rate))
        assert old["median_shape_error"] > 0.05, old
