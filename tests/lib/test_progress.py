"""crlb._lib.progress: one bar policy (a terminal only, never when quiet or silenced)."""

from __future__ import annotations

import sys

import pytest

from crlb._lib import progress

tqdm = pytest.importorskip("tqdm")


class _FakeTTY:
    def __init__(self, tty: bool = True):
        self.tty, self.text = tty, []

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text.append(s)

    def flush(self):
        pass


def test_bar_only_on_a_terminal(monkeypatch):
    monkeypatch.setattr(sys, "stderr", _FakeTTY(tty=False))
    assert not isinstance(progress.progress_bar(3, desc="x"), tqdm.tqdm)
    monkeypatch.setattr(sys, "stderr", _FakeTTY(tty=True))
    bar = progress.progress_bar(3, desc="x", initial=1)
    assert isinstance(bar, tqdm.tqdm) and bar.n == 1
    bar.close()
    assert not isinstance(progress.progress_bar(3, desc="x", show=False), tqdm.tqdm)


def test_forced_bar_and_silenced(monkeypatch):
    monkeypatch.setattr(sys, "stderr", _FakeTTY(tty=False))
    bar = progress.progress_bar(3, desc="x", show=True)
    assert isinstance(bar, tqdm.tqdm)
    bar.close()
    with progress.silenced():
        assert not progress.shown(True)
        assert not isinstance(progress.progress_bar(3, desc="x", show=True), tqdm.tqdm)
    assert progress.shown(True)


def test_track_yields_every_item_and_draws_on_a_terminal(monkeypatch):
    fake = _FakeTTY()
    monkeypatch.setattr(sys, "stderr", fake)
    assert list(progress.track(range(5), total=5, desc="steps", unit="step")) == list(range(5))
    assert "5/5" in "".join(fake.text)
    fake.text.clear()
    assert list(progress.track(iter("ab"), total=2, desc="s", show=False)) == ["a", "b"]
    assert fake.text == []


def test_silent_stand_in_counts(monkeypatch):
    bar = progress.progress_bar(10, desc="x", show=False, initial=2)
    bar.update(3)
    bar.close()
    assert bar.n == 5


def test_without_tqdm_there_is_no_bar(monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # import tqdm raises ImportError
    monkeypatch.setattr(sys, "stderr", _FakeTTY())
    assert list(progress.track(range(2), total=2, desc="x", show=True)) == [0, 1]
    assert progress.progress_bar(2, desc="x", show=True).n == 0
