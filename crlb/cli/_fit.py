"""Noise fitted to measured errors on the command line: ``g --fit`` and ``bound --noise-fit``.

``crlb g --fit errors.csv`` fits a noise family to the errors of a CSV file
(:func:`crlb.noise.read_errors`: one error [m] per line, optionally a LOS/NLOS
label column and a header) and prints the fit, ``g`` with its interval and the
AIC/BIC table of :func:`crlb.noise.compare_noise_models`.

``crlb bound net.json --noise-fit errors.csv`` fits the same way and bounds
the network with the fitted model. A bare ``FILE`` applies to every link;
``CLASS=FILE`` (repeatable) fits one model per ``link_class`` of the network,
and a bare ``FILE`` next to those applies to the classes not named.
"""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["add_fit_flags", "bound_noise", "run_g_fit"]

_CHOICES = ("los_nlos", "los_nlos_2sigma", "gaussian_mixture", "gaussian", "exgaussian", "best")


def add_fit_flags(p: argparse.ArgumentParser, *, bound: bool = False) -> None:
    """``--fit`` (``--noise-fit`` for ``bound``) and the options of the fit."""
    g = p.add_argument_group("noise fitted to measured errors (replaces the noise flags)")
    if bound:
        g.add_argument(
            "--noise-fit",
            action="append",
            metavar="[CLASS=]CSV",
            help="fit the noise to the errors [m] of CSV (one per line, optional LOS/NLOS label "
            "column 1/0 or los/nlos, optional header); CLASS=CSV for one link class "
            "(repeatable), a bare CSV for every other link",
        )
    else:
        g.add_argument(
            "--fit",
            metavar="CSV",
            help="fit the noise to the errors [m] of CSV (one per line, optional LOS/NLOS "
            "label column 1/0 or los/nlos, optional header) and print the fit and the "
            "AIC/BIC table",
        )
    g.add_argument(
        "--fit-model",
        choices=_CHOICES,
        default="los_nlos",
        help="family to fit (default los_nlos, the paper's mixture; best: the lowest BIC)",
    )
    g.add_argument(
        "--fit-loc",
        type=float,
        metavar="M",
        help="fix the LOS location [m] (0 is the paper's N(0, sigma^2)); fitted by default",
    )
    if not bound:
        g.add_argument(
            "--bootstrap",
            type=int,
            metavar="N",
            help="bootstrap percentile intervals from N resamples (default: observed information)",
        )
        g.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
        g.add_argument(
            "--confidence", type=float, default=0.95, help="level of the intervals (default 0.95)"
        )


def _fit(path: str, args: argparse.Namespace, **kw: Any):
    """``(fit, comparison)`` of the errors in ``path`` with the options in ``args``."""
    from crlb.errors import NotIdentifiableError
    from crlb.noise import compare_noise_models, fit_noise, read_errors

    errors, labels = read_errors(path)
    comparison = None
    model = args.fit_model
    if kw.pop("compare", False) or model == "best":
        comparison = compare_noise_models(errors, loc=args.fit_loc, **kw)
        model = comparison.best if model == "best" else model
    mixture = model not in ("gaussian", "exgaussian")
    try:
        fit = fit_noise(
            errors, model, labels if mixture else None, loc=args.fit_loc, **_interval_options(args)
        )
    except NotIdentifiableError as exc:
        hint = f"--fit-model {exc.suggestion}" if exc.suggestion else "another --fit-model"
        raise NotIdentifiableError(
            f"{path}: {exc}; on the command line: {hint} (or --fit-model best)",
            family=exc.family,
            reason=exc.reason,
            suggestion=exc.suggestion,
            path=path,
        ) from None
    return fit, comparison


def _interval_options(args: argparse.Namespace) -> dict[str, Any]:
    out: dict[str, Any] = {"confidence": getattr(args, "confidence", 0.95)}
    if getattr(args, "bootstrap", None):
        out.update(intervals="bootstrap", n_bootstrap=args.bootstrap, rng=args.seed)
    return out


def run_g_fit(args: argparse.Namespace) -> None:
    """``crlb g --fit CSV``: the fit, g with its interval, and the AIC/BIC table."""
    from ._common import emit

    fit, comparison = _fit(args.fit, args, compare=True, confidence=args.confidence)
    note = " (labels fitted; the table compares the errors alone)" if fit.labelled else ""
    text = "\n".join(
        [
            f"noise fitted to {args.fit}{note}",
            fit.summary(),
            f"model: {fit.model!r}",
            "",
            "models by BIC (lower is better):",
            comparison.table(),
        ]
    )
    payload = {"path": args.fit, "fit": fit.to_dict(), "comparison": comparison.to_dict()}
    emit(args, payload, text)


def _classes(G) -> set[str]:
    return {d.get("link_class", "default") for *_, d in G.edges(data=True)}


def bound_noise(args: argparse.Namespace, G) -> tuple[Any, dict[str, Any], str]:
    """The noise of ``bound --noise-fit``: ``(noise, JSON payload, text header)``.

    Raises
    ------
    InvalidParameterError
        ``--noise-fit`` with ``--noise-file``, an empty or repeated class, a
        class the network does not have, or two bare files.
    """
    from crlb.errors import InvalidParameterError

    if args.noise_file:
        raise InvalidParameterError(
            "--noise-fit and --noise-file both give the noise: use one", param="--noise-fit"
        )
    per_class: dict[str, str] = {}
    bare = []
    for item in args.noise_fit:
        cls, sep, path = item.partition("=")
        if not sep:
            bare.append(item)
        elif not cls or not path or cls in per_class:
            raise InvalidParameterError(
                f"--noise-fit {item!r}: expected CLASS=CSV with a new class, or CSV",
                param="--noise-fit",
            )
        else:
            per_class[cls] = path
    if len(bare) > 1:
        raise InvalidParameterError(
            f"--noise-fit: {len(bare)} files without a class ({', '.join(bare)}): one applies "
            "to every link not named CLASS=CSV",
            param="--noise-fit",
        )
    unknown = sorted(set(per_class) - _classes(G))
    if unknown:
        raise InvalidParameterError(
            f"--noise-fit: the network has no link_class {', '.join(map(repr, unknown))} (its "
            f"classes: {', '.join(map(repr, sorted(_classes(G))))})",
            param="--noise-fit",
        )
    fits = {cls: _fit(path, args)[0] for cls, path in per_class.items()}
    lines = [
        f"link class {cls!r}: {fit.model!r}, g = {fit.g:.6g} 1/m^2" for cls, fit in fits.items()
    ]
    noise: Any
    if bare and not per_class:
        fit = _fit(bare[0], args)[0]
        payload = {"all": {"path": bare[0], **fit.to_dict()}}
        header = f"noise fitted to {bare[0]}: {fit.model!r}, g = {fit.g:.6g} 1/m^2"
        return fit.model, payload, header + "\n"
    noise = {cls: fit.model for cls, fit in fits.items()}
    payload = {cls: {"path": per_class[cls], **fit.to_dict()} for cls, fit in fits.items()}
    if bare:
        rest = _fit(bare[0], args)[0]
        for cls in sorted(_classes(G) - set(noise)):
            noise[cls] = rest.model
            payload[cls] = {"path": bare[0], **rest.to_dict()}
            lines.append(f"link class {cls!r}: {rest.model!r}, g = {rest.g:.6g} 1/m^2")
    return noise, payload, "noise fitted per link class:\n" + "\n".join(lines) + "\n"
