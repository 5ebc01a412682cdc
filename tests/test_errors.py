"""crlb.errors: every exception class lives there, and carries its facts as fields."""

from __future__ import annotations

import importlib
import inspect
import pickle
import pkgutil

import numpy as np
import pytest

import crlb
import crlb.errors as errors
from crlb.errors import (
    FIELDS,
    AlmanacFormatError,
    CrlbError,
    InvalidNetworkError,
    InvalidParameterError,
    IrregularDensityError,
    LawNotApplicableError,
    NoScipyEquivalentError,
    NotLocalizableError,
    SweepError,
)


def test_fields_default_to_none_and_keep_what_is_given():
    exc = InvalidParameterError("sigma must be > 0, got -1.0")
    assert str(exc) == "sigma must be > 0, got -1.0"
    assert exc.fields == dict.fromkeys(FIELDS)
    exc = InvalidNetworkError("edge ('a', 'car'): ...", node="car", edge=("a", "car"))
    assert (exc.node, exc.edge, exc.param, exc.path) == ("car", ("a", "car"), None, None)
    assert CrlbError("x", path=__import__("pathlib").Path("a/b.json")).path == "a/b.json"


def test_subclass_constructors_keep_their_signatures_and_attributes():
    exc = NotLocalizableError(["a", 3], detail="no anchor")
    assert exc.agents == ("a", 3) and "2 agent(s) cannot be localized" in str(exc)
    assert exc.node is None
    exc = LawNotApplicableError("law", condition="rho N >= 1", values={"rho": 0.1}, param="rho")
    assert (exc.condition, exc.values, exc.param) == ("rho N >= 1", {"rho": 0.1}, "rho")
    exc = SweepError("failed", params={"n": 3}, replicate=2, seed=7)
    assert (exc.params, exc.replicate, exc.seed, exc.param) == ({"n": 3}, 2, 7, None)


def test_almanac_format_error_maps_source_and_line_onto_path_and_line():
    exc = AlmanacFormatError("week.alm", 4, "Eccentricity: not a number")
    assert str(exc) == "week.alm, line 4: Eccentricity: not a number"
    assert (exc.source, exc.path, exc.line, exc.column) == ("week.alm", "week.alm", 4, None)
    assert isinstance(exc, InvalidParameterError)
    empty = AlmanacFormatError("<text>", None, "no almanac records")
    assert str(empty) == "<text>: no almanac records" and empty.line is None


EXAMPLES = [
    InvalidParameterError("bad", param="sigma", path="f.toml", line=3, column=2),
    InvalidNetworkError("bad", node="car", edge=("a", "car")),
    IrregularDensityError("jump at 0"),
    NotLocalizableError(["a", "b"], detail="d", node="a"),
    LawNotApplicableError("law", condition="c", values={"x": 1.0}),
    SweepError("failed", params={"n": 3}, replicate=1, seed=np.random.SeedSequence(5)),
    AlmanacFormatError("x.alm", 7, "bad line"),
    NoScipyEquivalentError(crlb.Gaussian(1.0), "no mixtures here"),
]


@pytest.mark.parametrize("exc", EXAMPLES, ids=lambda e: type(e).__name__)
def test_every_error_survives_pickling_with_its_message_and_fields(exc):
    # a sweep worker's error reaches the parent process through pickle
    back = pickle.loads(pickle.dumps(exc))
    assert type(back) is type(exc) and str(back) == str(exc) and back.args == exc.args
    assert back.fields == exc.fields
    for name in ("agents", "condition", "values", "params", "replicate", "source", "model"):
        if hasattr(exc, name):
            assert repr(getattr(back, name)) == repr(getattr(exc, name))


def _crlb_modules():
    for info in pkgutil.walk_packages(crlb.__path__, "crlb."):
        if ".paper.checks." in info.name or ".paper.figures." in info.name:
            continue  # scripts, not library modules (they define no exceptions either)
        if info.name.endswith("__main__"):
            continue
        yield importlib.import_module(info.name)


def test_every_exception_class_of_crlb_is_defined_in_crlb_errors():
    defined = {
        (m.__name__, name)
        for m in _crlb_modules()
        for name, obj in vars(m).items()
        if inspect.isclass(obj)
        and issubclass(obj, (Exception, Warning))
        and obj.__module__ == m.__name__
    }
    assert {mod for mod, _ in defined} == {"crlb.errors"}
    assert {name for _, name in defined} == set(errors.__all__)


def test_the_top_level_exports_the_general_errors():
    sweep_only = ("SweepStoreWarning", "SweepWorkersWarning")
    general = {n for n in errors.__all__ if n not in ("AlmanacFormatError", *sweep_only)}
    assert general <= set(crlb.__all__)
    assert all(getattr(crlb, n) is getattr(errors, n) for n in general)
    assert crlb.gnss.AlmanacFormatError is AlmanacFormatError
    assert all(getattr(crlb.sweep, n) is getattr(errors, n) for n in sweep_only)
