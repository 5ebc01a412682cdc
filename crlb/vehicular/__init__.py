"""The paper's Section VI: a road of cooperating vehicles with satellite anchors.

:class:`Scenario` and :func:`simulate` generate the road, the V2V links with
their LOS/NLOS chains, the visible satellites and the INS readings;
:func:`run_filter` is the paper's cooperative particle filter; :func:`ls_track`
the least-squares GPS receiver of Fig. 7; :func:`experiment` and :func:`run`
run them against the full and causal CRLB on the same simulated graphs, and
:func:`run_section6_sweep` the paper's parameter sweeps. Their figures are in
:mod:`crlb.plotting` (:func:`crlb.plotting.plot_sweep`,
:func:`crlb.plotting.plot_steps`, :func:`crlb.plotting.plot_run`).

==================  ============================================================
module              holds
==================  ============================================================
``_scenario``       :class:`Scenario`, :func:`simulate`, :class:`Simulation`
``_filter``         :func:`run_filter`: predict, weight, resample, move
``_gps_receiver``   :func:`ls_fixes`, :func:`ls_track` (the LS baseline)
``_config``         :class:`RunConfig` and its sources (files, overrides, sweeps)
``_bounds``         :func:`scenario_bounds`, :func:`split_bounds`
``_persistent``     :func:`persistent_bounds` (persistent LOS/NLOS states)
``_mirror``         :func:`mirror_study` (the mirror ambiguity over replicates)
``_detector``       :func:`consistency_flags` (the particle spread vs the CRLB)
``_experiment``     :func:`experiment`, :func:`run`, :func:`section6_task`
``_section6``       :func:`run_section6_sweep`, :func:`reduce_sweep`,
                    :func:`reduce_steps`
==================  ============================================================
"""

from ._bounds import scenario_bounds, split_bounds
from ._config import (
    RunConfig,
    as_config,
    config_from_mapping,
    config_from_params,
    load_config,
    merge_config,
    parse_overrides,
)
from ._detector import consistency_flags
from ._experiment import (
    Experiment,
    error_vectors,
    experiment,
    mirror_locked,
    position_errors,
    run,
    save_run,
    section6_task,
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
from ._mirror import MirrorStudy, mirror_study
from ._persistent import PersistentBounds, link_runs, persistent_bounds
from ._scenario import MPH, Scenario, Simulation, scenario_from_mapping, simulate
from ._section6 import (
    FULL_REPLICATES,
    FULL_SIZE,
    QUICK_REPLICATES,
    QUICK_SIZE,
    reduce_steps,
    reduce_sweep,
    run_section6_sweep,
)

__all__ = [
    "DIVERGED_OFF_ROAD",
    "DIVERGED_READINGS",
    "FIX_OK",
    "FULL_REPLICATES",
    "FULL_SIZE",
    "MPH",
    "NO_FIX_FEW_SATELLITES",
    "NO_FIX_NOT_CONVERGED",
    "NO_FIX_SINGULAR",
    "QUICK_REPLICATES",
    "QUICK_SIZE",
    "Experiment",
    "FilterResult",
    "FilterSettings",
    "LsFixes",
    "MirrorStudy",
    "PersistentBounds",
    "RunConfig",
    "Scenario",
    "Simulation",
    "as_config",
    "config_from_mapping",
    "config_from_params",
    "consistency_flags",
    "error_vectors",
    "experiment",
    "link_runs",
    "link_update",
    "load_config",
    "ls_fixes",
    "ls_track",
    "merge_config",
    "mirror_locked",
    "mirror_study",
    "multinomial_resample",
    "parse_overrides",
    "persistent_bounds",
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
