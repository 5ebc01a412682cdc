"""crlb: Cramer-Rao bounds for cooperative localization in LOS/NLOS multipath.

Implements and checks Ekambaram, Ramchandran and Sengupta, "Collaborative High
Accuracy Localization in Mobile Multipath Environments": the separation
principle ``F = g(p) F_G``, the scaling laws for anchors and agents, the mobile
bound, a cooperative particle filter and design tools.

>>> import crlb
>>> G = crlb.random_network(25, 5, radius=0.45, size=1.0, rng=1)
>>> noise = crlb.los_nlos(0.5, crlb.Gaussian(0.01), crlb.ExGaussian(0.01, tau=0.05))
>>> b = crlb.network_bounds(G, noise)
>>> b.rmse.shape, bool(b.localizable.all())
((25,), True)
"""

from typing import TYPE_CHECKING

from crlb._lib.lazy import by_module, lazy_attributes

__version__ = "0.2.0.dev0"

# Every public name and the module that defines it. Nothing below is imported
# until first use (PEP 562), so `import crlb` and `crlb --help` stay instant;
# a new name is one entry here, one in __all__ and one in the TYPE_CHECKING block.
_LAZY: dict[str, tuple[str, ...]] = {
    ".arrays": ("ArrayNetwork", "array_network", "network_from_adjacency", "radius_network"),
    ".bounds": ("PositionBounds", "network_bounds", "position_bounds"),
    ".errors": (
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
    ),
    ".fisher": ("fisher_matrix", "geometry_matrix"),
    ".information": ("fisher_information", "los_nlos_information"),
    ".measurements": (
        "RSS",
        "Bearing",
        "Elevation",
        "Proximity",
        "Pseudorange",
        "QuantizedRSS",
        "Range",
    ),
    ".mobile": (
        "MobileBounds",
        "ins_information",
        "mobile_bounds",
        "mobile_fisher",
    ),
    ".mobile_files": ("read_mobile", "write_mobile"),
    ".network": ("agents", "anchors", "random_network", "read_network", "write_network"),
    ".noise": (
        "ExGaussian",
        "Exponential",
        "Gaussian",
        "Mixture",
        "NoiseModel",
        "Uniform",
        "compare_noise_models",
        "fit_los_nlos",
        "from_scipy",
        "los_nlos",
    ),
    ".scaling": (
        "agent_law",
        "agent_law_corollary",
        "anchor_law",
        "rho_disk",
        "rho_square",
        "rho_torus",
        "schur_complement",
    ),
}

if TYPE_CHECKING:  # what type checkers and IDEs see; at run time the table above serves
    from . import motion  # noqa: F401  (crlb.motion.constant_velocity, ...: see mobile_bounds)
    from .arrays import ArrayNetwork, array_network, network_from_adjacency, radius_network
    from .bounds import PositionBounds, network_bounds, position_bounds
    from .errors import (
        BandwidthSensitivityWarning,
        CrlbError,
        InvalidNetworkError,
        InvalidParameterError,
        IrregularDensityError,
        LawNotApplicableError,
        NoScipyEquivalentError,
        NotIdentifiableError,
        NotLocalizableError,
        SweepError,
    )
    from .fisher import fisher_matrix, geometry_matrix
    from .information import fisher_information, los_nlos_information
    from .measurements import RSS, Bearing, Elevation, Proximity, Pseudorange, QuantizedRSS, Range
    from .mobile import (
        MobileBounds,
        ins_information,
        mobile_bounds,
        mobile_fisher,
    )
    from .mobile_files import read_mobile, write_mobile
    from .network import agents, anchors, random_network, read_network, write_network
    from .noise import (
        ExGaussian,
        Exponential,
        Gaussian,
        Mixture,
        NoiseModel,
        Uniform,
        compare_noise_models,
        fit_los_nlos,
        from_scipy,
        los_nlos,
    )
    from .scaling import (
        agent_law,
        agent_law_corollary,
        anchor_law,
        rho_disk,
        rho_square,
        rho_torus,
        schur_complement,
    )

__all__ = [
    "RSS",
    "ArrayNetwork",
    "BandwidthSensitivityWarning",
    "Bearing",
    "CrlbError",
    "Elevation",
    "ExGaussian",
    "Exponential",
    "Gaussian",
    "InvalidNetworkError",
    "InvalidParameterError",
    "IrregularDensityError",
    "LawNotApplicableError",
    "Mixture",
    "MobileBounds",
    "NoScipyEquivalentError",
    "NoiseModel",
    "NotIdentifiableError",
    "NotLocalizableError",
    "PositionBounds",
    "Proximity",
    "Pseudorange",
    "QuantizedRSS",
    "Range",
    "SweepError",
    "Uniform",
    "agent_law",
    "agent_law_corollary",
    "agents",
    "anchor_law",
    "anchors",
    "array_network",
    "compare_noise_models",
    "fisher_information",
    "fisher_matrix",
    "fit_los_nlos",
    "from_scipy",
    "geometry_matrix",
    "ins_information",
    "los_nlos",
    "los_nlos_information",
    "mobile_bounds",
    "mobile_fisher",
    "network_bounds",
    "network_from_adjacency",
    "position_bounds",
    "radius_network",
    "random_network",
    "read_mobile",
    "read_network",
    "rho_disk",
    "rho_square",
    "rho_torus",
    "schur_complement",
    "write_mobile",
    "write_network",
]

# Names that lived at the top level in 0.1 and now belong to a subpackage.
_MOVED = {
    "Almanac": "crlb.gnss",
    "read_yuma": "crlb.gnss",
    "write_yuma": "crlb.gnss",
    "gps_nominal": "crlb.gnss",
    "galileo_nominal": "crlb.gnss",
    "DesignProblem": "crlb.design",
    "DesignResult": "crlb.design",
    "Scenario": "crlb.vehicular",
    "Simulation": "crlb.vehicular",
    "FilterSettings": "crlb.vehicular",
    "FilterResult": "crlb.vehicular",
    "run_filter": "crlb.vehicular",
    "run_sweep": "crlb.sweep",
    "summarize": "crlb.sweep",
    "law_study": "crlb.scaling",
    "anchor_law_task": "crlb.scaling",
    "agent_law_task": "crlb.scaling",
    "inverse_diagonal_blocks": "crlb.linalg",
    "block_tridiagonal_bounds": "crlb.mobile",
}


# modules that load as attributes on first use (``crlb.gnss.read_yuma(...)`` after ``import crlb``)
_SUBMODULES = (
    "arrays",
    "bounds",
    "cli",
    "design",
    "errors",
    "fisher",
    "gnss",
    "information",
    "linalg",
    "measurements",
    "mobile",
    "motion",
    "network",
    "noise",
    "paper",
    "plotting",
    "scaling",
    "sweep",
    "symbolic",
    "vehicular",
)

__getattr__, __dir__ = lazy_attributes(
    __name__,
    by_module(_LAZY),
    globals(),
    submodules=_SUBMODULES,
    moved=_MOVED,
    moved_in="crlb 0.2",
)
