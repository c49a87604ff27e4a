"""The package's layers, read from its source with ``ast`` (issue 17).

Four rules:

(a) an environment (a module under ``hirl/envs``) is a leaf of the experiment code: it
    imports none of the experiment layer (the discretizer, the learners, the IRL, the
    segmentation, the harnesses, the book helpers), at module level or inside a function;
(b) no module imports another module's private (underscore) name: what is shared is
    public, so a reader can tell a module's interface from its internals;
(c) no module of ``hirl/book`` imports a chapter's module (``hirl/book/<name>.py`` with a
    ``book/<name>.md``) other than its own: what two chapters share lives in a module of
    its own (``hirl.book``, ``hirl.book.grid_tables``, ``hirl.book.two_goals``), so a
    change to one chapter cannot move another's numbers;
(d) one module defines the demonstration types: no class named for a demonstration is
    defined outside ``hirl.demonstrations``.

The scan is a pure function of the source text, tested here on small written-out
modules, then applied to every module of ``hirl/``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "hirl"
BOOK = PACKAGE.parent / "book"

#: Modules of the experiment layer, which an environment must not import.
EXPERIMENT_LAYER = ("discretize", "continuous", "experiments", "parking", "methods", "irl", "segmentation",
                    "augment", "linear_q", "simulated_rl", "rl", "summary", "claims", "book")


def module_name(path: Path, root: Path = PACKAGE) -> str:
    """``hirl/envs/acrobot.py`` -> ``hirl.envs.acrobot`` (``__init__.py`` -> the package)."""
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


def violations(sources: dict[str, tuple[str, bool]], package: str = "hirl") -> list[str]:
    """The broken rules (a) and (b) of modules ``name -> (source, is_package)``, one readable line each."""
    layer = {f"{package}.{m}" for m in EXPERIMENT_LAYER}
    found = []
    for name, line, target, alias, full in resolved_imports(sources):
        in_envs = name.startswith(f"{package}.envs.") or name == f"{package}.envs"
        if in_envs and any(full == m or full.startswith(m + ".") for m in layer):
            found.append(f"{name}:{line} (an environment) imports the experiment layer: {full}")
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


def package_sources(root: Path = PACKAGE) -> dict[str, tuple[str, bool]]:
    return {module_name(p, root): (p.read_text(), p.name == "__init__.py") for p in sorted(root.rglob("*.py"))}


# --- the scan, on written-out modules -------------------------------------------------


def test_relative_imports_resolve_against_the_module():
    src = "from .mdp import TabularMDP\nfrom ..book import glue\nfrom . import stats\nimport numpy as np\n"
    assert imports(src, "hirl.envs.acrobot") == [
        (1, "hirl.envs.mdp", "TabularMDP"), (2, "hirl.book", "glue"), (3, "hirl.envs", "stats"),
        (4, "numpy", None)]
    # inside a package's __init__, "." is the package itself
    assert imports("from .gridworld import GridWorld\n", "hirl.envs", is_package=True) == [
        (1, "hirl.envs.gridworld", "GridWorld")]


def test_an_environment_importing_the_experiment_layer_is_caught_even_inside_a_function():
    sources = {
        "hirl.envs.toy": ("import numpy as np\n\ndef setup():\n    from ..discretize import Grid\n", False),
        "hirl.envs.ok": ("from ..mdp import TabularMDP\nfrom .toy import thing\n", False),
        "hirl.envs.other": ("from hirl import continuous\n", False),
        "hirl.continuous": ("", False),
        "hirl.discretize": ("from .envs.toy import thing\n", False),  # the layer may import envs
        "hirl.mdp": ("", False),
    }
    assert violations(sources) == [
        "hirl.envs.other:1 (an environment) imports the experiment layer: hirl.continuous",
        "hirl.envs.toy:4 (an environment) imports the experiment layer: hirl.discretize",
    ]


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
