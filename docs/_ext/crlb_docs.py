"""Sphinx glue for the crlb documentation (loaded by ``docs/conf.py``).

* :func:`resolve_alias`: a reference to any public name of an object finds the
  one page that documents it. Each object is documented once, under the first
  public namespace that exports it (``crlb`` first, then the theory modules,
  then the subpackages, see ``docs/api/``); ``crlb.mobile.mobile_bounds``,
  ``crlb.scaling.rho_disk`` or a relative ``rho_disk`` inside
  ``crlb.scaling`` then link to ``crlb.mobile_bounds``, ``crlb.rho_disk``.
* :func:`data_docstring`: a constant re-exported by a package gets the ``#:``
  comment (or string) that documents it in the private module defining it.
* :func:`check_api_complete`: every name in the ``__all__`` of every module
  in :data:`API_MODULES` is documented (a warning, so an error under ``-W``).
* :func:`figure_scraper`: the gallery collects the
  :class:`matplotlib.figure.Figure` objects crlb's plotting functions return
  (they use no pyplot, so sphinx-gallery's own scraper does not see them).
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
import warnings
from typing import Any

from sphinx.util import logging

logger = logging.getLogger(__name__)

#: Modules whose ``__all__`` is the public API; each must be documented in full.
API_MODULES = (
    "crlb",
    "crlb.errors",
    "crlb.noise",
    "crlb.information",
    "crlb.measurements",
    "crlb.quantized",
    "crlb.network",
    "crlb.fisher",
    "crlb.bounds",
    "crlb.mobile",
    "crlb.mobile_files",
    "crlb.linalg",
    "crlb.scaling",
    "crlb.design",
    "crlb.gnss",
    "crlb.vehicular",
    "crlb.sweep",
    "crlb.plotting",
    "crlb.paper",
    "crlb.paper.figures",
    "crlb.symbolic",
    "crlb.symbolic.compare",
    "crlb.symbolic.derive",
    "crlb.symbolic.geometry",
    "crlb.symbolic.ins",
    "crlb.symbolic.laws",
    "crlb.symbolic.noise",
    "crlb.symbolic.separation",
    "crlb.cli",
)

#: Packages documented elsewhere; without network access there is no
#: intersphinx inventory for them, so references to them are not links.
EXTERNAL = re.compile(
    r"^~?(numpy|np|scipy|networkx|nx|matplotlib|xarray|dask|distributed|sympy|numba|"
    r"tqdm|argparse|pathlib|collections|typing|concurrent|mpmath|tomllib|yaml|json|"
    r"os|io|datetime|multiprocessing|dataclasses|warnings)(\.|$)"
)
BUILTINS = {
    "int", "float", "str", "bool", "bytes", "complex", "tuple", "list", "dict", "set",
    "frozenset", "object", "type", "None", "callable", "Exception", "ValueError",
    "TypeError", "KeyError", "RuntimeError", "OSError", "RuntimeWarning", "UserWarning",
    "Warning", "Path", "Ellipsis",
}  # fmt: skip


_MISSING = object()


def _lookup(dotted: str) -> Any:
    """The object ``dotted`` names, with Python's attribute semantics, or ``_MISSING``.

    Attributes win over submodules of the same name (``crlb.symbolic.derive``
    is the function the package exports, not the module it shadows); a
    submodule is imported only where no attribute exists.
    """
    parts = dotted.split(".")
    try:
        obj: Any = importlib.import_module(parts[0])
    except Exception:
        return _MISSING
    for i, part in enumerate(parts[1:], start=1):
        if hasattr(obj, part):
            obj = getattr(obj, part)
            continue
        # not an attribute: a submodule, or a name of a module that an
        # attribute of the same name shadows
        for modname, attr in ((".".join(parts[: i + 1]), None), (".".join(parts[:i]), part)):
            try:
                found = importlib.import_module(modname)
            except Exception:
                continue
            if attr is None:
                obj = found
                break
            if hasattr(found, attr):
                obj = getattr(found, attr)
                break
        else:
            return _MISSING
    return obj


def _documented(env: Any) -> dict[tuple[str, int], str]:
    """``(last name, id(object)) -> documented full name`` of every crlb object."""
    objects = env.domaindata["py"]["objects"]
    cache = getattr(env, "_crlb_documented", None)
    if cache is None or cache[0] != len(objects):
        table: dict[tuple[str, int], str] = {}
        for fullname, entry in objects.items():
            if not fullname.startswith("crlb") or entry.objtype == "module":
                continue
            obj = _lookup(fullname)
            if obj is not _MISSING:
                table.setdefault((fullname.rsplit(".", 1)[-1], id(obj)), fullname)
        cache = (len(objects), table)
        env._crlb_documented = cache
    return cache[1]


def _candidates(node: Any, target: str) -> list[str]:
    """Full names a (possibly relative) reference may mean, most specific first."""
    module = node.get("py:module") or ""
    klass = node.get("py:class") or ""
    names = []
    if module and klass:
        names.append(f"{module}.{klass}.{target}")
    if module:
        names.append(f"{module}.{target}")
    # A docstring is written in the module that defines the object, which may be
    # a private module whose names the page's namespace does not re-export.
    page = node["refdoc"].rsplit("/", 1)[-1]
    owner = _lookup(page) if page.startswith("crlb") else _MISSING
    if owner is not _MISSING:
        home = getattr(owner, "__module__", None) or ""
        qual = getattr(owner, "__qualname__", "")
        if inspect.isclass(owner) and home:
            names.append(f"{home}.{qual}.{target}")
        if home:
            names.append(f"{home}.{target}")
        if not (inspect.isclass(owner) or callable(owner)) and isinstance(owner, type(sys)):
            names.append(f"{owner.__name__}.{target}")
    names.append(target)
    return [n for n in names if n.startswith("crlb")]


def _is_private(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("."))


def resolve_alias(app: Any, env: Any, node: Any, contnode: Any) -> Any:
    """``missing-reference``: link an alias of a documented crlb object to its page.

    A target that names an existing private object (``crlb.linalg._singular``)
    is rendered as code: private names have no page by design. A field of a
    documented dataclass (``Placement.guarantee``) links to its class, whose
    Attributes section describes it. Anything else stays unresolved, which
    ``nitpicky`` reports.
    """
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip("~.")
    if EXTERNAL.match(target) or target in BUILTINS:
        return contnode  # no inventory for these: plain code, no warning
    table = _documented(env)
    domain = env.get_domain("py")

    def link(documented: str, reftype: str) -> Any:
        return domain.resolve_xref(
            env, node["refdoc"], app.builder, reftype, documented, node, contnode
        )

    for name in _candidates(node, target):
        obj = _lookup(name)
        if obj is not _MISSING:
            documented = table.get((name.rsplit(".", 1)[-1], id(obj)))
            if documented is not None:
                return link(documented, node["reftype"])
            if _is_private(name):
                return contnode
        parent_name, _, field = name.rpartition(".")
        parent = _lookup(parent_name) if parent_name else _MISSING
        if inspect.isclass(parent) and field in _fields(parent):
            documented = table.get((parent_name.rsplit(".", 1)[-1], id(parent)))
            if documented is not None:
                return link(documented, "class")
    return None


def _fields(cls: type) -> set[str]:
    """Attribute names a class declares: dataclass fields and annotations."""
    names = set(getattr(cls, "__dataclass_fields__", {}))
    for klass in cls.__mro__:
        names.update(getattr(klass, "__annotations__", {}))
    return names


def _attribute_comment(package: str, name: str, obj: Any) -> list[str] | None:
    """The ``#:`` comment or string that documents ``obj`` as ``name`` in ``package``."""
    from sphinx.pycode import ModuleAnalyzer

    prefix = package + "."
    modules = [m for m in sorted(sys.modules) if m == package or m.startswith(prefix)]
    # the module that holds this very object first (two modules may reuse a name)
    modules.sort(key=lambda m: getattr(sys.modules[m], name, None) is not obj)
    for modname in modules:
        try:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except Exception:
            continue
        if ("", name) in docs:
            return list(docs[("", name)])
    return None


def data_docstring(app: Any, what: str, name: str, obj: Any, options: Any, lines: list) -> None:
    """``autodoc-process-docstring``: a constant's own documentation, not its type's.

    autodoc reads ``#:`` comments only in the module named in the directive, so
    a constant that a package re-exports from a private module would show no
    text, or the docstring of its type (a sympy ``Symbol``'s, say).
    """
    if what != "data" or not name.startswith("crlb."):
        return
    package, _, attr = name.rpartition(".")
    type_doc = inspect.cleandoc(type(obj).__doc__ or "")
    if "\n".join(lines).strip() not in (type_doc, ""):
        return  # documented where it is exported
    comment = _attribute_comment(package, attr, obj)
    lines[:] = comment if comment else []


def check_api_complete(app: Any, env: Any) -> None:
    """``env-check-consistency``: every public name has a page."""
    table = _documented(env)
    for modname in API_MODULES:
        module = importlib.import_module(modname)
        for attr in module.__all__:
            obj = getattr(module, attr)
            if (attr, id(obj)) not in table:
                logger.warning(
                    "public name %s.%s is not in the API reference (docs/api/)", modname, attr
                )


_SCRAPED: dict[str, set[int]] = {}


def figure_scraper(block: Any, block_vars: dict, gallery_conf: dict, **kwargs: Any) -> str:
    """Save the new :class:`~matplotlib.figure.Figure` objects of an example."""
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst

    seen = _SCRAPED.setdefault(str(block_vars["src_file"]), set())
    figures = [
        value
        for value in block_vars["example_globals"].values()
        if isinstance(value, Figure)
        and id(value) not in seen
        and getattr(value.canvas, "manager", None) is None  # pyplot's are scraped already
    ]
    rsts = []
    for fig, path in zip(figures, block_vars["image_path_iterator"]):
        seen.add(id(fig))
        fig.savefig(path, dpi=100)
        rsts.append(figure_rst([path], gallery_conf["src_dir"]))
    return "".join(rsts)


#: The gallery in the order of the user guide; examples not listed come after, by name.
GALLERY_ORDER = (
    "plot_noise_g.py",
    "plot_network_bounds.py",
    "plot_anchor_law.py",
    "plot_mobile_bounds.py",
    "plot_sky.py",
    "plot_particle_filter.py",
    "plot_design.py",
    "plot_placement.py",
    "plot_sweep.py",
    "plot_symbolic.py",
)


class GalleryOrder:
    """sphinx-gallery's ``within_subsection_order``: :data:`GALLERY_ORDER` first."""

    def __init__(self, src_dir: str) -> None:
        self.src_dir = src_dir

    def __call__(self, filename: str) -> tuple[int, str]:
        rank = GALLERY_ORDER.index(filename) if filename in GALLERY_ORDER else len(GALLERY_ORDER)
        return rank, filename

    def __repr__(self) -> str:
        return "<GalleryOrder>"


def _route_numpydoc_warnings() -> None:
    """Make numpydoc's complaints (an unknown section, ...) Sphinx warnings.

    numpydoc reports a docstring it cannot fully parse with
    :func:`warnings.warn`, which ``sphinx-build -W`` does not count; as Sphinx
    warnings they fail the build like a broken reference.
    """
    warnings.filterwarnings("always", category=UserWarning, module="numpydoc")
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if "numpydoc" in str(filename):
            logger.warning("numpydoc: %s", message, type="numpydoc")
        else:
            previous(message, category, filename, lineno, file, line)

    warnings.showwarning = show


def setup(app: Any) -> dict[str, Any]:
    _route_numpydoc_warnings()
    app.connect("missing-reference", resolve_alias)
    app.connect("autodoc-process-docstring", data_docstring, priority=400)
    app.connect("env-check-consistency", check_api_complete)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
