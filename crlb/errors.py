"""Exceptions raised by crlb.

Every error names what was wrong and where (the node, edge, parameter or
file line), so a user can fix the input without reading the source. The same
facts are attributes of the exception, so a caller never parses the message:

>>> import crlb
>>> try:
...     crlb.random_network(4, 3, radius=1.0, size=1.0, dim=4)
... except crlb.InvalidParameterError as exc:
...     print(exc.param, "|", exc)
dim | dim must be 2 or 3, got 4

Fields that do not apply are None (:attr:`CrlbError.fields` lists them all).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from os import PathLike
from typing import Any

__all__ = [
    "AlmanacFormatError",
    "BandwidthSensitivityWarning",
    "CrlbError",
    "InvalidNetworkError",
    "InvalidParameterError",
    "IrregularDensityError",
    "LawNotApplicableError",
    "NoScipyEquivalentError",
    "NotIdentifiableError",
    "NotLocalizableError",
    "SweepError",
    "SweepStoreWarning",
    "SweepWorkersWarning",
]

FIELDS = ("param", "node", "edge", "path", "line", "column")


class CrlbError(Exception):
    """Base class of every error raised by crlb.

    Parameters
    ----------
    *args
        The message (as for :class:`Exception`).
    param : str, optional
        The parameter or settings key at fault: ``"sigma"``, ``"--size"``,
        or a key path in a settings file, ``"veh.nlos.tau"``.
    node : hashable, optional
        The network node at fault (its label in the graph).
    edge : tuple, optional
        The network edge at fault, ``(u, v)``.
    path : str or path-like, optional
        The file at fault (stored as a str).
    line, column : int, optional
        1-based position of the problem in that file.

    Attributes
    ----------
    param, node, edge, path, line, column
        As given; None when not applicable.

    Examples
    --------
    >>> exc = CrlbError("bad.json: line 3 column 7: Expecting value", path="bad.json", line=3)
    >>> exc.path, exc.line, exc.column
    ('bad.json', 3, None)
    """

    param: str | None
    node: Hashable | None
    edge: tuple | None
    path: str | None
    line: int | None
    column: int | None

    def __init__(
        self,
        *args: object,
        param: str | None = None,
        node: Hashable | None = None,
        edge: tuple | None = None,
        path: str | PathLike[str] | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        super().__init__(*args)
        self.param = param
        self.node = node
        self.edge = edge
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column

    @property
    def fields(self) -> dict[str, Any]:
        """The structured fields as a dict, ``{"param": ..., ..., "column": ...}``.

        Handy to re-raise with more context and the same fields:
        ``InvalidParameterError(f"{where}: {exc}", **{**exc.fields, "path": where})``.

        Examples
        --------
        >>> CrlbError("x", node="car").fields["node"]
        'car'
        """
        return {name: getattr(self, name) for name in FIELDS}

    def __reduce__(self):
        # Exception pickles as cls(*args): subclasses whose constructor takes
        # other arguments (NotLocalizableError, LawNotApplicableError, ...) would
        # not survive a trip to a worker process and back.
        return _restore, (type(self), self.args, self.__dict__)


def _restore(cls: type[CrlbError], args: tuple, state: dict) -> CrlbError:
    exc = cls.__new__(cls)
    exc.args = args
    exc.__dict__.update(state)
    return exc


class InvalidParameterError(CrlbError, ValueError):
    """A parameter is outside its domain (for example ``sigma <= 0``)."""


class InvalidNetworkError(CrlbError, ValueError):
    """A network graph breaks the conventions documented in :mod:`crlb.network`."""


class IrregularDensityError(CrlbError, ValueError):
    """A noise density violates the regularity conditions of Theorem 1.

    The Fisher information of a location family is finite only if the density
    is differentiable on its support and takes equal values at both ends of it
    (the assumptions of the paper's separation principle). A pure exponential
    (a jump at 0) or a uniform density (jumps at both ends) violates them.
    """


class NoScipyEquivalentError(CrlbError, NotImplementedError):
    """A noise model has no equivalent distribution in the installed ``scipy.stats``.

    ``Mixture.to_scipy()`` needs ``scipy.stats.Mixture`` and
    ``scipy.stats.make_distribution`` (scipy 1.15 or later).

    Attributes
    ----------
    model : object
        The noise model that could not be converted.
    """

    def __init__(self, model: Any, detail: str, **fields: Any) -> None:
        self.model = model
        super().__init__(f"{model!r} has no scipy.stats equivalent here: {detail}", **fields)


class NotIdentifiableError(CrlbError, ValueError):
    """Measured errors cannot identify the parameters of the noise model fitted to them.

    Raised by the fits of :mod:`crlb.noise` (:func:`crlb.noise.fit_noise`,
    :func:`crlb.noise.fit_los_nlos`) when there are too few samples, when a
    mixture component collapses (no NLOS tail, no LOS core), or when the
    log-likelihood is flat at the fit.

    Attributes
    ----------
    family : str
        The model that was fitted (``"los_nlos"``, ``"gaussian"``, ...).
    reason : str
        What failed, as a short code: ``"too_few_samples"``, ``"no_nlos"``,
        ``"no_los"``, ``"tau_collapse"``, ``"sigma_collapse"``
        or ``"flat_likelihood"``.
    suggestion : str or None
        The model the data support instead, where there is one (``"gaussian"``
        when there is no NLOS tail, ``"exgaussian"`` when there is no LOS core).

    Examples
    --------
    >>> exc = NotIdentifiableError("no tail", family="los_nlos", reason="no_nlos",
    ...                            suggestion="gaussian")
    >>> exc.reason, exc.suggestion, exc.param
    ('no_nlos', 'gaussian', 'errors')
    """

    def __init__(
        self,
        message: str,
        *,
        family: str,
        reason: str,
        suggestion: str | None = None,
        **fields: Any,
    ) -> None:
        fields.setdefault("param", "errors")
        super().__init__(message, **fields)
        self.family = family
        self.reason = reason
        self.suggestion = suggestion


class NotLocalizableError(CrlbError):
    """Some agents have an infinite position bound (a singular Fisher matrix).

    Attributes
    ----------
    agents : tuple
        Labels of the agents whose position is not identifiable from the
        measurements (their bound is infinite).
    """

    def __init__(self, agents: Sequence[Hashable], detail: str = "", **fields: Any) -> None:
        self.agents = tuple(agents)
        shown = ", ".join(repr(a) for a in self.agents[:20])
        more = f" and {len(self.agents) - 20} more" if len(self.agents) > 20 else ""
        msg = f"{len(self.agents)} agent(s) cannot be localized (infinite CRLB): {shown}{more}"
        if detail:
            msg += f"; {detail}"
        super().__init__(msg, **fields)


class LawNotApplicableError(CrlbError):
    """An asymptotic law is outside its domain: its expression is not a valid information matrix.

    Attributes
    ----------
    condition : str
        The violated condition, e.g. ``"rho (N + M) >= N + 1"``.
    values : dict
        The numbers that violate it.
    """

    def __init__(self, message: str, *, condition: str, values: dict, **fields: Any) -> None:
        self.condition = condition
        self.values = dict(values)
        super().__init__(message, **fields)


class SweepError(CrlbError):
    """A sweep task failed (or returned an invalid result), or its backend did.

    Attributes
    ----------
    params : dict or None
        Grid point of the failing unit (None if the backend failed).
    replicate : int or None
        Replicate index of the failing unit.
    seed : numpy.random.SeedSequence or None
        Seed of the failing unit: ``task(params, np.random.default_rng(seed))``
        reproduces the failure in-process.
    """

    def __init__(
        self,
        msg: str,
        *,
        params: Mapping[str, Any] | None = None,
        replicate: int | None = None,
        seed: Any = None,
        **fields: Any,
    ) -> None:
        super().__init__(msg, **fields)
        self.params = params
        self.replicate = replicate
        self.seed = seed


class AlmanacFormatError(InvalidParameterError):
    """A YUMA almanac file is malformed.

    Attributes
    ----------
    source : str
        The file name, or ``"<text>"`` when the almanac was given as a string
        (the same as :attr:`path`).
    line : int or None
        The 1-based line number of the problem (``None`` for an empty file).

    Examples
    --------
    >>> exc = AlmanacFormatError("week.alm", 4, "Eccentricity: not a number")
    >>> str(exc), exc.path, exc.line
    ('week.alm, line 4: Eccentricity: not a number', 'week.alm', 4)
    """

    def __init__(self, source: str, line: int | None, message: str, **fields: Any) -> None:
        where = f"{source}, line {line}" if line is not None else source
        super().__init__(f"{where}: {message}", path=source, line=line, **fields)

    @property
    def source(self) -> str:
        """The file name, or ``"<text>"`` (an alias of :attr:`path`)."""
        return self.path


class SweepStoreWarning(UserWarning):
    """A sweep store could not be used as asked: a file of it was unreadable (its units are
    computed again), or it cannot be written (results are computed but not saved)."""


class SweepWorkersWarning(UserWarning):
    """A sweep asked for more worker processes than the machine can run; fewer are used."""


class BandwidthSensitivityWarning(UserWarning):
    """The Fisher information of a kernel density estimate depends on its bandwidth.

    :func:`crlb.noise.empirical` issues it with ``g`` at half and twice the
    bandwidth, so the user sees how much of ``g`` is a choice rather than data.
    """
