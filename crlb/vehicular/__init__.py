"""The paper's Section VI: a road of cooperating vehicles with satellite anchors.

:class:`Scenario` and :func:`simulate` generate the road, the V2V links with
their LOS/NLOS chains, the visible satellites and the INS readings;
:func:`run_filter` is the paper's cooperative particle filter; :func:`ls_track`
the least-squares GPS receiver of Fig. 7; :func:`experiment` and :func:`run`
run them against the full and causal CRLB on the same simulated graphs, and
:func:`run_section6_sweep` the paper's parameter sweeps.
"""

from ._experiment import (
    Experiment,
    RunConfig,
    as_config,
    config_from_mapping,
    config_from_params,
    experiment,
    load_config,
    merge_config,
    parse_overrides,
    plot_steps,
    plot_sweep,
    position_errors,
    reduce_steps,
    reduce_sweep,
    run,
    run_section6_sweep,
    save_run,
    scenario_bounds,
    section6_task,
    split_bounds,
    split_errors,
)
from ._filter import (
    DIVERGED_OFF_ROAD,
    DIVERGED_READINGS,
    FilterResult,
    FilterSettings,
    link_update,
    multinomial_resample,
    run_filter,
)
from ._gps_receiver import (
    FIX_OK,
    NO_FIX_FEW_SATELLITES,
    NO_FIX_NOT_CONVERGED,
    NO_FIX_SINGULAR,
    LsFixes,
    ls_fixes,
    ls_track,
)
from ._scenario import MPH, Scenario, Simulation, scenario_from_mapping, simulate

__all__ = [
    "DIVERGED_OFF_ROAD",
    "DIVERGED_READINGS",
    "FIX_OK",
    "MPH",
    "NO_FIX_FEW_SATELLITES",
    "NO_FIX_NOT_CONVERGED",
    "NO_FIX_SINGULAR",
    "Experiment",
    "FilterResult",
    "FilterSettings",
    "LsFixes",
    "RunConfig",
    "Scenario",
    "Simulation",
    "as_config",
    "config_from_mapping",
    "config_from_params",
    "experiment",
    "link_update",
    "load_config",
    "ls_fixes",
    "ls_track",
    "merge_config",
    "multinomial_resample",
    "parse_overrides",
    "plot_steps",
    "plot_sweep",
    "position_errors",
    "reduce_steps",
    "reduce_sweep",
    "run",
    "run_filter",
    "run_section6_sweep",
    "save_run",
    "scenario_bounds",
    "scenario_from_mapping",
    "section6_task",
    "simulate",
    "split_bounds",
    "split_errors",
]
