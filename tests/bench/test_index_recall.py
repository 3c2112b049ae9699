"""The index's recall among many skills (p2a.bench.index_recall), cut down."""

from p2a.bench.index_recall import index_recall_rows, summarise_index_recall


def test_recall_rows_rank_the_prompts_own_skill_and_summarise_per_k_and_fraction():
    rows = index_recall_rows(["Angle", "Sshape"], ks=[1, 3], skills=80, fractions=[0.3, 0.9],
                             candidates=5)
    assert len(rows) == 2 * 2 * (6 + 4)                     # demos K .. 6, two fractions
    assert all(r["skills"] == 80 and r["rank"] >= 1 for r in rows)
    assert all(r["recalled"] == (r["rank"] <= 5) for r in rows)
    table = summarise_index_recall(rows)
    assert [(s["k"], s["fraction"]) for s in table] == [(1, 0.3), (1, 0.9), (1, None),
                                                        (3, 0.3), (3, 0.9), (3, None)]
    assert table[2]["prompts"] == 24 and table[5]["prompts"] == 16
    assert table[1]["recall"] == 1.0 and table[4]["recall"] == 1.0   # 90 % prompts: found
    fit = index_recall_rows(["Angle"], ks=[1], skills=80, fractions=[0.3], tempo=None,
                            index={"prefixes": 20})
    paced = [r for r in rows if r["shape"] == "Angle" and r["k"] == 1 and r["fraction"] == 0.3]
    assert sum(r["rank"] for r in paced) < sum(r["rank"] for r in fit)
