"""The package's layers, read from its source with ``ast`` (issue 17).

Four rules:

(a) a domain (a module under ``hirl/domains``) lies below the experiment layer: of the
    package it imports only the tools in ``DOMAIN_TOOLS`` (argument checks, random
    streams, tabular MDPs, the demonstration type, the discretizer its cells are) and
    modules of its own domain or ``hirl.domains.compiled``, at module level or inside a
    function. An environment (a domain's ``env`` module, and ``compiled``) is stricter, a
    leaf: only ``ENV_TOOLS``. So no domain imports a learner, the IRL, the segmentation,
    a harness, the claims or the book, nor another domain;
(b) no module imports another module's private (underscore) name: what is shared is
    public, so a reader can tell a module's interface from its internals;
(c) no module of ``hirl/book`` imports a chapter's module (``hirl/book/<name>.py`` with a
    ``book/<name>.md``) other than its own: what two chapters share lives in a module of
    its own (``hirl.book``, ``hirl.book.grid_tables``, ``hirl.book.two_goals``), so a
    change to one chapter cannot move another's numbers;
(d) one module defines the demonstration types: no class named for a demonstration is
    defined outside ``hirl.demonstrations``;
(e) one harness runs work in parallel: only ``hirl.runner`` imports a parallel backend
    (joblib, dask, multiprocessing, concurrent.futures), so every sweep runs locally or on a
    cluster alike, with one BLAS thread per task.

The scan is a pure function of the source text, tested here on small written-out
modules, then applied to every module of ``hirl/``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "hirl"
BOOK = PACKAGE.parent / "book"

#: The modules of ``hirl`` a domain's environment may import: nothing that learns.
ENV_TOOLS = ("validation", "streams", "mdp")
#: ... and what the rest of a domain (its expert, its cells and features) may import besides:
#: the one demonstration type, and the discretizer (a tool of the model, not a learner:
#: :mod:`hirl.discretize` imports only :mod:`hirl.mdp`). The learners' feature maps
#: (:mod:`hirl.linear_q`) are not here: a learner's representation is the experiment's choice.
DOMAIN_TOOLS = ENV_TOOLS + ("demonstrations", "discretize")
#: Modules of the experiment layer (what neither list allows; for the reader, the rule is
#: the allow-lists above, so a new experiment module is refused without being named here).
EXPERIMENT_LAYER = ("continuous", "experiments", "experiment", "registry", "parking", "methods", "irl",
                    "segmentation", "augment", "linear_q", "simulated_rl", "rl", "runner", "summary", "claims",
                    "verdicts", "book")
#: Packages that run work in parallel: only the runner may import them (rule e).
PARALLEL_BACKENDS = ("joblib", "dask", "distributed", "multiprocessing", "concurrent")


def module_name(path: Path, root: Path = PACKAGE) -> str:
    """``hirl/domains/acrobot/env.py`` -> ``hirl.domains.acrobot.env`` (``__init__.py`` -> the package)."""
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(source: str, module: str, is_package: bool = False):
    """Every import of ``source`` (the module ``module``) as (line, imported module, name or None).

    Relative imports are resolved against ``module``; ``import a.b`` gives ``("a.b", None)``,
    ``from a import b`` gives ``("a", "b")``. Imports inside functions count too.
    """
    package = module.split(".") if is_package else module.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name, None) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            out += [(node.lineno, target, alias.name) for alias in node.names]
    return out


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def resolved_imports(sources: dict[str, tuple[str, bool]]):
    """Every import of every module, as (module, line, target, name or None, the module imported).

    ``from hirl import book`` imports the module hirl.book: where ``target.name`` is one of
    ``sources`` the import is of that module, else of ``target``.
    """
    for name, (source, is_pkg) in sorted(sources.items()):
        for line, target, alias in imports(source, name, is_pkg):
            full = f"{target}.{alias}" if alias and f"{target}.{alias}" in sources else target
            yield name, line, target, alias, full


def _within(full: str, module: str) -> bool:
    return full == module or full.startswith(module + ".")


def domain_violation(name: str, full: str, package: str = "hirl") -> str | None:
    """Rule (a) for one import of ``full`` by ``name``: why it breaks the layer, or None."""
    domains = f"{package}.domains"
    if not _within(name, domains) or not _within(full, package) or full == package:
        return None
    parts = name.split(".")
    compiled = f"{domains}.compiled"
    is_env = name == compiled or (len(parts) > 3 and parts[3] == "env")
    own = ".".join(parts[:3]) if len(parts) >= 3 else None   # hirl.domains.<name>
    if full in (domains, compiled) or (own and _within(full, own) and not is_env):
        return None  # the shared interface, or (but for an environment) its own domain
    if own and _within(full, own):
        return f"{name}:{{line}} (an environment) imports its own domain's upper modules: {full}"
    if _within(full, domains):
        return f"{name}:{{line}} (a domain) imports another domain: {full}"
    tools = ENV_TOOLS if is_env else DOMAIN_TOOLS
    if any(_within(full, f"{package}.{t}") for t in tools):
        return None
    kind = "an environment" if is_env else "a domain"
    return f"{name}:{{line}} ({kind}) imports above its layer: {full}"


def violations(sources: dict[str, tuple[str, bool]], package: str = "hirl") -> list[str]:
    """The broken rules (a) and (b) of modules ``name -> (source, is_package)``, one readable line each."""
    found = []
    for name, line, target, alias, full in resolved_imports(sources):
        why = domain_violation(name, full, package)
        if why:
            found.append(why.format(line=line))
        if not (target == package or target.startswith(package + ".")):
            continue  # another package's private names are its own business
        private = [p for p in full.split(".") if _is_private(p)]
        if alias and full == target and _is_private(alias):
            private.append(alias)
        if private and full != name:
            found.append(f"{name}:{line} imports a private name of another module: "
                         f"{target}{'.' + alias if alias else ''}")
    return found


def chapter_violations(sources: dict[str, tuple[str, bool]], chapters, package: str = "hirl") -> list[str]:
    """Rule (c): imports of a chapter's module ``hirl.book.<chapter>`` by another module of ``hirl.book``."""
    modules = {f"{package}.book.{c}" for c in chapters}
    found = []
    for name, line, _, _, full in resolved_imports(sources):
        hit = next((m for m in modules if full == m or full.startswith(m + ".")), None)
        msg = f"{name}:{line} imports the chapter module {hit}"
        if name.startswith(f"{package}.book") and hit and hit != name and msg not in found:
            found.append(msg)   # one line per import statement
    return found


def demonstration_classes(sources: dict[str, tuple[str, bool]], home: str = "hirl.demonstrations") -> list[str]:
    """Rule (d): classes named for a demonstration defined outside ``home``."""
    return [f"{name}:{node.lineno} defines {node.name}" for name, (source, _) in sorted(sources.items())
            if name != home for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.ClassDef) and "demonstration" in node.name.lower()]


def parallel_imports(sources: dict[str, tuple[str, bool]], home: str = "hirl.runner") -> list[str]:
    """Every import of a parallel backend outside ``home``, as "module:line imports backend"."""
    found = []
    for mod, (src, is_pkg) in sorted(sources.items()):
        if mod == home:
            continue
        for line, full, _ in imports(src, mod, is_pkg):
            hit = f"{mod}:{line} imports {full}"
            if full.split(".")[0] in PARALLEL_BACKENDS and hit not in found:   # once per line
                found.append(hit)
    return found


def package_sources(root: Path = PACKAGE) -> dict[str, tuple[str, bool]]:
    return {module_name(p, root): (p.read_text(), p.name == "__init__.py") for p in sorted(root.rglob("*.py"))}


# --- the scan, on written-out modules -------------------------------------------------


def test_relative_imports_resolve_against_the_module():
    src = "from ..mdp import TabularMDP\nfrom ...book import glue\nfrom . import expert\nimport numpy as np\n"
    assert imports(src, "hirl.domains.acrobot.env") == [
        (1, "hirl.domains.mdp", "TabularMDP"), (2, "hirl.book", "glue"), (3, "hirl.domains.acrobot", "expert"),
        (4, "numpy", None)]
    # inside a package's __init__, "." is the package itself
    assert imports("from .env import GridWorld\n", "hirl.domains.gridworld", is_package=True) == [
        (1, "hirl.domains.gridworld.env", "GridWorld")]


def test_a_domain_importing_the_experiment_layer_is_caught_even_inside_a_function():
    sources = {
        # an expert may use the demonstration type and the discretizer, but no learner
        "hirl.domains.toy.expert": ("import numpy as np\nfrom ...demonstrations import Demonstration\n"
                                    "from .env import step\n\ndef plan():\n    from ...rl import q_learning\n",
                                    False),
        # an environment is a leaf: not even the discretizer
        "hirl.domains.toy.env": ("from ...validation import check_int\nfrom ..compiled import CompiledDomain\n"
                                 "\ndef cells():\n    from ...discretize import Grid\n    from .expert import plan\n",
                                 False),
        "hirl.domains.toy.features": ("from ...discretize import Grid\nfrom hirl.linear_q import TileFeatures\n"
                                      "from hirl import continuous\n", False),
        "hirl.domains.other.expert": ("from ..toy.env import step\nfrom .. import compiled\n", False),
        "hirl.domains.compiled": ("from ..streams import keyed_rng\nfrom .. import demonstrations\n", False),
        "hirl.domains": ("", True),
        "hirl.continuous": ("from .domains.toy.env import step\n", False),  # the layer may import domains
        "hirl.discretize": ("", False), "hirl.demonstrations": ("", False), "hirl.validation": ("", False),
        "hirl.rl": ("", False), "hirl.linear_q": ("", False), "hirl.streams": ("", False),
    }
    assert violations(sources) == [
        "hirl.domains.compiled:2 (an environment) imports above its layer: hirl.demonstrations",
        "hirl.domains.other.expert:1 (a domain) imports another domain: hirl.domains.toy.env",
        "hirl.domains.toy.env:5 (an environment) imports above its layer: hirl.discretize",
        "hirl.domains.toy.env:6 (an environment) imports its own domain's upper modules: hirl.domains.toy.expert",
        "hirl.domains.toy.expert:6 (a domain) imports above its layer: hirl.rl",
        "hirl.domains.toy.features:2 (a domain) imports above its layer: hirl.linear_q",
        "hirl.domains.toy.features:3 (a domain) imports above its layer: hirl.continuous",
    ]


def test_the_tools_a_domain_may_import_reach_no_experiment_module():
    # Rule (a) checks a domain's own imports; this closes it: what the tools import is tools
    # or domains again, so no domain reaches a learner through a tool.
    assert not set(DOMAIN_TOOLS) & set(EXPERIMENT_LAYER)
    sources = package_sources()
    allowed = {f"hirl.{t}" for t in DOMAIN_TOOLS}
    for name, line, _, _, full in resolved_imports(sources):
        if name in allowed and _within(full, "hirl") and full != "hirl":
            assert full in allowed or _within(full, "hirl.domains"), f"{name}:{line} imports {full}"
    assert {"hirl.domains.gridworld.env", "hirl.domains.acrobot.expert", "hirl.domains.parking.env",
            "hirl.domains.pinball.features", "hirl.domains.compiled"} <= set(sources)


def test_a_private_name_of_another_module_is_caught():
    sources = {
        "hirl.a": ("from .b import _helper, public\nfrom .b import __version__\n", False),
        "hirl.b": ("def _helper(): pass\npublic = 1\n__version__ = '1'\n", False),
        "hirl.c": ("from sklearn.utils import _safe_indexing\nimport hirl._private\n", False),
        "hirl._private": ("", False),
    }
    assert violations(sources) == [
        "hirl.a:1 imports a private name of another module: hirl.b._helper",
        "hirl.c:2 imports a private name of another module: hirl._private",
    ]


# --- the package ----------------------------------------------------------------------

def test_no_module_breaks_the_layers(capsys):
    found = violations(package_sources())
    if found:
        print(f"{len(found)} import(s) break the package's layers:\n  " + "\n  ".join(found))
    assert not found, "\n".join(found)


def test_a_chapter_module_importing_another_chapters_module_is_caught():
    sources = {
        "hirl.book": ("from ..stats import mean_ci\n", True),
        "hirl.book.grid_tables": ("from .. import methods\n", False),
        "hirl.book.maze": ("from . import grid_tables\nfrom .grid_tables import key\nfrom . import mp as _mp\n", False),
        "hirl.book.mp": ("from . import key\nfrom .grid_tables import key\n\ndef f():\n    from .maze import x\n", False),
        "hirl.book.acro": ("from hirl.book.pinball import interval\nfrom .acro import y\n", False),
        "hirl.book.pinball": ("", False),
        "hirl.other": ("from .book.mp import key\n", False),    # outside hirl.book: not this rule's
    }
    assert chapter_violations(sources, ["maze", "mp", "acro", "pinball"]) == [
        "hirl.book.acro:1 imports the chapter module hirl.book.pinball",
        "hirl.book.maze:3 imports the chapter module hirl.book.mp",
        "hirl.book.mp:5 imports the chapter module hirl.book.maze",
    ]


def test_no_chapter_module_imports_another_chapters():
    chapters = sorted(p.stem for p in BOOK.glob("*.md"))
    assert {"motion_planning", "maze_two_rooms", "pinball", "acrobot", "augmentation", "maxent_irl"} <= set(chapters)
    found = chapter_violations(package_sources(), chapters)
    assert not found, "\n".join(found)


def test_demonstration_types_are_defined_in_one_module():
    toy = {"hirl.demonstrations": ("class Demonstration: pass\nclass Demonstrations: pass\n", False),
           "hirl.irl": ("class Demonstrations:\n    pass\nclass MaxEntIRL: pass\n", False),
           "hirl.synthetic": ("class LabelledTrajectories: pass\n", False)}
    assert demonstration_classes(toy) == ["hirl.irl:1 defines Demonstrations"]
    found = demonstration_classes(package_sources())
    assert not found, "\n".join(found)


def test_a_parallel_backend_outside_the_runner_is_caught():
    toy = {"hirl.runner": ("from joblib import Parallel\nimport distributed\n", False),
           "hirl.book.tsc": ("def run():\n    from joblib import Parallel, delayed\n", False),
           "hirl.sweep": ("import concurrent.futures as cf\nfrom multiprocessing import Pool\nimport numpy\n", False),
           "hirl.experiment": ("from .runner import map_tasks\n", False)}
    assert parallel_imports(toy) == ["hirl.book.tsc:2 imports joblib", "hirl.sweep:1 imports concurrent.futures",
                                     "hirl.sweep:2 imports multiprocessing"]


def test_only_the_runner_runs_work_in_parallel():
    found = parallel_imports(package_sources())
    assert not found, "\n".join(found)
