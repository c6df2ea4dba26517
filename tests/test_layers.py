"""The layers of the package, read from its source: who may import whom, no private names across modules, module sizes."""

import ast
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[1] / "src" / "asmm"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SOURCE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules(package: str = "") -> list:
    folder = SOURCE / package if package else SOURCE
    return sorted(folder.rglob("*.py"))


def _absolute(node: ast.ImportFrom, path: Path) -> str:
    """The absolute module an ``from ... import`` statement of the file ``path`` names."""
    if node.level == 0:
        return node.module or ""
    package = _module_name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    base = package[: len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(path: Path) -> list:
    """(line, absolute module) of every import in ``path``, at any depth (lazy imports in functions too)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            found.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            module = _absolute(node, path)
            found.append((node.lineno, module))
            found.extend((node.lineno, f"{module}.{alias.name}") for alias in node.names)  # a submodule imported by name
    return found


def _reaches(package: str, forbidden: str) -> list:
    return [f"{path.relative_to(SOURCE.parent)}:{line} imports {module}"
            for path in _modules(package) for line, module in _imports(path)
            if module == forbidden or module.startswith(forbidden + ".")]


@pytest.mark.parametrize("package, forbidden", [
    ("control", "asmm.character"),  # the paper's engine knows no human arm
    ("kinematics", "asmm.character"),  # generic chains
    ("kinematics", "asmm.control"),
    ("parallel", "asmm.experiments"),  # running work knows no experiment: the tasks are passed in
])
def test_a_layer_does_not_import_the_layers_above_it(package, forbidden):
    assert _reaches(package, forbidden) == []


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _private_reaches(path: Path, text: str | None = None) -> list:
    """Where the module ``path`` (of source ``text``, the file's by default) imports a private name of another
    module of the package, or reads one through a name it imported from the package (other libraries' names
    are theirs: ``os._exit`` is public)."""
    tree = ast.parse(path.read_text() if text is None else text, filename=str(path))
    siblings = {p.stem for p in path.parent.iterdir()}  # a private module of its own package (a C extension) is its own
    imported, out = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and _absolute(node, path).split(".")[0] == "asmm":
            for alias in node.names:
                if _private(alias.name) and not (node.level == 1 and node.module is None and alias.name in siblings):
                    out.append(f"{node.lineno}: from {'.' * node.level}{node.module or ''} import {alias.name}")
                imported.add(alias.asname or alias.name)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "asmm":
                    imported.add(alias.asname or alias.name.split(".")[0])
                    out.extend(f"{node.lineno}: import {alias.name}" for part in alias.name.split(".")[1:] if _private(part))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            root = node.value
            while isinstance(root, ast.Attribute):
                root = root.value
            if isinstance(root, ast.Name) and root.id in imported:
                out.append(f"{node.lineno}: {ast.unparse(node)}")
    return sorted(out, key=lambda found: int(found.split(":")[0]))


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SOURCE)))
def test_no_module_reaches_another_modules_private_names(path):
    assert _private_reaches(path) == []


def test_the_private_name_check_sees_both_kinds_of_reach():
    text = ("import os\nfrom .chain import _local_parts\nfrom .. import fileio\nfileio._digest(b'')\n"
            "from .base import ChainBase\nChainBase._q\nos._exit\n")
    found = _private_reaches(SOURCE / "kinematics" / "probe.py", text)  # a module of asmm.kinematics, not on disk
    assert found == ["2: from .chain import _local_parts", "4: fileio._digest", "6: ChainBase._q"]


def test_the_layer_check_sees_relative_and_lazy_imports():
    found = {module for _, module in _imports(SOURCE / "control" / "learned_map.py")}
    assert "asmm.memory" in found  # from ..memory import GRNNRegressor
    assert "asmm.kinematics.urdf" in found  # imported in a function, on first use


#: Largest number of lines of a module, and of a module of the command line (argument parsing and dispatch).
MAX_LINES, MAX_CLI_LINES = 600, 400


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SOURCE)))
def test_modules_stay_small(path):
    limit = MAX_CLI_LINES if path.parent.name == "cli" else MAX_LINES
    assert len(path.read_text().splitlines()) <= limit
