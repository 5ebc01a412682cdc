"""A deployment study at city scale: one unit is one random network's exact per-agent bounds.

:func:`deployment_bounds_task` is a :func:`crlb.sweep.run_sweep` task: it draws
a uniform deployment (built as a :class:`crlb.ArrayNetwork`, no networkx
graph), computes every agent's exact bound by selected inversion and returns
the summary statistics. Twenty deployments of 1e5 agents are a few minutes of
one core, the size of study that :mod:`crlb.sweep` spreads over a Dask
cluster (``benchmarks/bench_dask.py`` measures the speed-up).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from crlb._lib.validate import integer, positive, real
from crlb.bounds import network_bounds
from crlb.network import random_network
from crlb.noise import Gaussian
from crlb.sweep import task

__all__ = ["DEPLOYMENT_TASK_PARAMETERS", "deployment_bounds_task"]

#: The grid names :func:`deployment_bounds_task` accepts (all optional but ``n_agents``).
DEPLOYMENT_TASK_PARAMETERS = ("n_agents", "anchor_fraction", "degree", "sigma", "dim", "torus")


@task("crlb.scaling.deployment_bounds")
def deployment_bounds_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict:
    """Exact per-agent bounds of one uniform random deployment in the unit square (cube).

    Parameters
    ----------
    params : mapping
        ``n_agents`` (int >= 1); ``anchor_fraction`` (anchors per agent,
        default 0.05); ``degree`` (mean number of neighbours, default 10: the
        radius is ``sqrt(degree / (pi n))`` in 2-D, ``(3 degree / (4 pi n))^(1/3)``
        in 3-D); ``sigma`` (Gaussian ranging noise [m in field units], default
        0.01); ``dim`` (2 or 3, default 2); ``torus`` (bool, default False).
    rng : numpy.random.Generator
        The deployment's only source of randomness.

    Returns
    -------
    dict
        ``n_localizable``, ``fraction_localizable``, ``mean_rmse_localizable``,
        ``median_rmse_localizable`` and ``max_rmse_localizable`` [m] (NaN when no
        agent is localizable: a sweep stores numbers), ``n_links``.

    Examples
    --------
    >>> out = deployment_bounds_task({"n_agents": 200}, np.random.default_rng(1))
    >>> 0.0 < out["fraction_localizable"] <= 1.0
    True
    """
    unknown = set(params) - set(DEPLOYMENT_TASK_PARAMETERS)
    if unknown:
        from crlb.errors import InvalidParameterError

        name = sorted(unknown)[0]
        raise InvalidParameterError(
            f"deployment_bounds_task: unknown parameter {name!r} "
            f"(known: {', '.join(DEPLOYMENT_TASK_PARAMETERS)})",
            param=name,
        )
    n = integer("n_agents", params["n_agents"], minimum=1)
    frac = real("anchor_fraction", params.get("anchor_fraction", 0.05), minimum=0.0)
    degree = positive("degree", params.get("degree", 10.0))
    dim = integer("dim", params.get("dim", 2))
    m = round(frac * n)
    total = n + m
    if dim == 3:
        radius = float((3.0 * degree / (4.0 * np.pi * total)) ** (1.0 / 3.0))
    else:
        radius = float(np.sqrt(degree / (np.pi * total)))
    net = random_network(
        n,
        m,
        radius=min(radius, 1.0),
        size=1.0,
        dim=dim,
        torus=bool(params.get("torus", False)),
        rng=rng,
        as_arrays=True,
    )
    b = network_bounds(net, Gaussian(params.get("sigma", 0.01)), sparse=True, allow_singular=True)
    ok = np.asarray(b.localizable)
    rmse = np.asarray(b.rmse)[ok]
    stat = (lambda f: float(f(rmse))) if rmse.size else (lambda f: float("nan"))
    return {
        "n_localizable": int(ok.sum()),
        "fraction_localizable": float(ok.mean()),
        "mean_rmse_localizable": stat(np.mean),
        "median_rmse_localizable": stat(np.median),
        "max_rmse_localizable": stat(np.max),
        "n_links": int(net.n_edges),
    }


deployment_bounds_task.sweep_parameters = DEPLOYMENT_TASK_PARAMETERS  # type: ignore[attr-defined]
