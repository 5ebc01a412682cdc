"""crlb._lib.quote: input quoted in messages is cut to about 80 characters."""

from __future__ import annotations

import numpy as np

from crlb._lib.quote import MAX_QUOTE, quote


def test_short_values_are_their_repr():
    for value in ("false", 1.5, None, True, [1, 2], {"a": 1}, (0, 1), np.float64(2.0)):
        assert quote(value) == repr(value)


def test_long_strings_keep_head_and_tail_and_say_how_long():
    line = "ID: " + "9" * 5_000_000 + "END"
    text = quote(line)
    assert len(text) < MAX_QUOTE + 30
    assert (
        text.startswith("'ID: 99") and "..." in text and text.endswith("END' (5000007 characters)")
    )


def test_long_containers_keep_their_first_items():
    assert quote(list(range(1000))) == "[0, 1, 2, 3, 4, 5, ...] (1000 items)"
    nested = [[[[[1]]]]]
    assert quote(nested) == "[[[[...]]]]"  # deep nesting is cut too
    assert len(quote({str(i): i for i in range(10_000)})) < 100


def test_huge_integers_and_arrays_are_cut():
    assert len(quote(10**4000)) < 100
    assert len(quote(np.zeros(10**6))) < 200
