"""
From measured ranging errors to a design answer
===============================================

A ranging campaign gives, for every link, the measured minus the surveyed
distance. Here 1500 such errors are simulated (70% LOS readings
``N(0.1 m, (0.3 m)^2)``, the rest delayed by an exponential excess of mean
1.5 m), written to a CSV file and read back; the paper's LOS/NLOS mixture is
fitted to them by maximum likelihood, AIC/BIC check that the data support it
over simpler models, and the fitted noise answers how many anchors a
deployment needs. See :doc:`/guide/noise_fitting`.
"""

import tempfile
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import crlb
from crlb.design import DesignProblem, design
from crlb.noise import fit_noise, read_errors
from crlb.plotting import plot_design

truth = crlb.los_nlos(0.7, crlb.Gaussian(0.3, loc=0.1), crlb.ExGaussian(0.3, tau=1.5, loc=0.1))
path = Path(tempfile.mkdtemp()) / "errors.csv"
np.savetxt(path, truth.sample(1500, rng=7), fmt="%.4f", header="error_m", comments="")
errors, labels = read_errors(path)  # labels is None: the file has no LOS/NLOS column

# %%
# The fit: EM over the unknown LOS/NLOS classes, then Newton to the maximum;
# intervals from the observed information (``intervals="bootstrap"`` for
# bootstrap percentiles). ``loc`` is a common bias of the ranging, fitted
# unless fixed (``loc=0.0`` is the paper's ``N(0, sigma^2)``); ``g`` does not
# depend on it.
fit = crlb.fit_los_nlos(errors)
print(fit.summary())

# %%
# Which model do the errors support? The paper's mixture wins by a wide margin
# in BIC; a single Gaussian of the same errors has a far smaller ``g``.
comparison = crlb.compare_noise_models(errors)
print(comparison.table())

gauss = fit_noise(errors, "gaussian").model
n = np.linspace(errors.min() - 0.5, errors.max(), 600)
fig = Figure(figsize=(9, 3.6), layout="constrained")
ax_lin, ax_log = fig.subplots(1, 2)
for ax in (ax_lin, ax_log):
    ax.hist(errors, bins=80, density=True, color="0.85", label="measured errors")
    ax.plot(n, fit.model.pdf(n), "k", label=f"fitted mixture, g = {fit.g:.3g} 1/m^2")
    ax.plot(n, fit.alpha * fit.los.pdf(n), "--", label=f"LOS part, alpha = {fit.alpha:.2f}")
    ax.plot(n, (1 - fit.alpha) * fit.nlos.pdf(n), ":", label="NLOS part")
    ax.plot(n, gauss.pdf(n), label=f"best Gaussian, g = {1 / gauss.var:.3g} 1/m^2")
    ax.set(xlabel="ranging error [m]", ylabel="density [1/m]")
ax_lin.legend(fontsize=8)
ax_log.set(yscale="log", ylim=(1e-4, 3))

# %%
# The design question with the fitted noise: ten agents in a 60 m square,
# links within 35 m, and 0.3 m on the 90th-percentile agent in 90% of
# deployments, at the fitted LOS fraction and at the ends of its 95%
# interval (small Monte Carlo sizes: 35 deployments per M).
lo, hi = fit.interval_of("alpha")
problem = DesignProblem(
    n_agents=10,
    size=60.0,
    radius=35.0,
    target=0.3,
    alpha=(lo, fit.alpha, hi),
    los=fit.los,
    nlos=fit.nlos,
    statistic="q90",
)
result = design(problem, replicates=35, seed=0, workers=1)
print(result.to_text())
fig_design = plot_design(result)
