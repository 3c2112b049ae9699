from experiments.open_set import ceiling_rows


def _row(known, fraction, score, shape="A", best="A", ambiguous=False):
    return {"known": known, "fraction": fraction, "score": score, "matched_fraction": 0.5,
            "shape": shape, "best": best, "ambiguous": ambiguous}


def test_the_ceiling_counts_known_prompts_below_the_absent_ones_per_fraction():
    absent = [_row(False, 0.5, s) for s in (0.010, 0.030, 0.040)] + [_row(False, 0.3, 0.001)]
    known = [_row(True, 0.5, 0.005), _row(True, 0.5, 0.020), _row(True, 0.5, 0.002, best="B"),
             _row(True, 0.5, 0.003, ambiguous=True), _row(True, 0.9, 0.020)]
    # none of the three absent prompts at f >= 0.5 may commit: the threshold stays at 0.010;
    # a wrong best skill or an ambiguous prompt never counts; f = 0.3 is not reported
    assert ceiling_rows(absent + known, [0.0, 1.0], 0.0) == {"0.5": 1 / 4, "0.9": 0.0}
    # one of three may (share 1/3): the threshold rises to the next absent score, 0.030
    assert ceiling_rows(absent + known, [0.0, 1.0], 1 / 3) == {"0.5": 2 / 4, "0.9": 1.0}
