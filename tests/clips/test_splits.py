"""The chronological split by recording day: counts, proportions, few days."""

from __future__ import annotations

import pandas as pd

from windcam.clips import split_days


def days(n: int) -> list[str]:
    return [d.strftime("%Y-%m-%d") for d in pd.date_range("2024-01-01", periods=n, freq="3D")]


def counts(assign: dict[str, str]) -> tuple[int, int, int]:
    values = list(assign.values())
    return values.count("train"), values.count("val"), values.count("test")


def test_day_counts_in_order():
    d = days(14)
    out = split_days(list(reversed(d)) + d[:3], (9, 2, 3))  # unsorted, duplicated
    assert [out[x] for x in d] == ["train"] * 9 + ["val"] * 2 + ["test"] * 3


def test_proportions_when_counts_do_not_add_up():
    # 6.43/1.43/2.14 days: floors 6/1/2, the spare day to the largest remainder (a tie: the earlier split)
    assert counts(split_days(days(10), (9, 2, 3))) == (7, 1, 2)
    assert counts(split_days(days(20), (0.7, 0.15, 0.15))) == (14, 3, 3)
    assert counts(split_days(days(7), (1, 0, 0))) == (7, 0, 0)  # no val/test asked for


def test_three_or_more_days_give_val_and_test_a_day():
    assert counts(split_days(days(3), (0.9, 0.05, 0.05))) == (1, 1, 1)
    assert counts(split_days(days(4), (0.9, 0.05, 0.05))) == (2, 1, 1)


def test_fewer_than_three_days():
    assert split_days([], (9, 2, 3)) == {}
    assert counts(split_days(days(1), (9, 2, 3))) == (1, 0, 0)
    two = split_days(days(2), (9, 2, 3))
    assert two[days(2)[0]] == "train" and counts(two) == (1, 0, 1)
