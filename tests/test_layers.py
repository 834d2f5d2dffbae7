"""The package's layers point one way, core -> diagnostics -> CLI: the core (frame state,
settings, manifest, assembly, GL, renderer, pipeline, probe, sequence, progress, image and
video output, the parallel seam) imports nothing above it; the diagnostics (measurements and their typed
results) import nothing of the CLI, neither its option groups (cliutil) nor a command
(commands/, cli, ...); the option groups import no command; and no import statement,
inside a function or not, closes a cycle. Read from the source, so a function-local
import counts as much as a top-level one."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "bloom_passage"
CORE = {
    "state",
    "settings",
    "resources",
    "contract",
    "assembly",
    "gl",
    "programs",
    "renderer",
    "pipeline",
    "probe",
    "sequence",
    "progress",
    "images",
    "encoder",
    "manifest",
    "cache",
    "query",
    "parallel",
    "trees",
}
# The CLI's top, what no layer below imports (commands/: a diagnostic's subcommand a module).
COMMANDS = {"cli", "server", "__main__", "commands"}
ARGUMENTS = {"cliutil"}  # the CLI's shared option groups (a package), used by the commands only


def _module_name(path: Path) -> str:
    """Dotted name under the package; a sub-package's __init__.py is the sub-package itself."""
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def _is_module(parts) -> bool:
    return (PACKAGE / Path(*parts[:-1], parts[-1] + ".py")).is_file() or (
        PACKAGE / Path(*parts, "__init__.py")
    ).is_file()


def _imports() -> dict[str, set[str]]:
    """Every module of the package and the package modules it imports (anywhere in it)."""
    found = {}
    for path in PACKAGE.rglob("*.py"):
        name = _module_name(path)
        package = name.split(".") if path.name == "__init__.py" and name != "__init__" else name.split(".")[:-1]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package[: len(package) - node.level + 1] if node.level > 1 else package
                stem = [*base, *(node.module.split(".") if node.module else [])]
                for alias in node.names:  # `from . import steps` names a module
                    candidate = ".".join([*stem, alias.name])
                    targets.add(candidate if _is_module([*stem, alias.name]) else ".".join(stem))
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("bloom_passage"):
                targets.add(node.module.removeprefix("bloom_passage").lstrip("."))
            elif isinstance(node, ast.Import):
                targets |= {
                    a.name.removeprefix("bloom_passage.") for a in node.names if a.name.startswith("bloom_passage.")
                }
        found[name] = {t for t in targets if t and t != name and t != "__init__"}
    return found


# The measurements' layer: the diagnostics, and the render gate built on them (check/).
DIAGNOSTICS = {"diagnostics", "check"}


def _layer(name: str) -> str:
    if name.split(".")[0] in DIAGNOSTICS:
        return "diagnostics"
    if name.split(".")[0] in CORE:
        return "core"
    if name.split(".")[0] in ARGUMENTS:
        return "arguments"
    assert name.split(".")[0] in COMMANDS or name == "__init__", f"bloom_passage/{name}.py is in no layer of this test"
    return "commands"


def test_the_core_imports_nothing_above_it():
    upward = sorted(
        f"{m} -> {t}" for m, ts in _imports().items() if _layer(m) == "core" for t in ts if _layer(t) != "core"
    )
    assert upward == []


def test_the_diagnostics_import_nothing_of_the_cli():
    upward = sorted(
        f"{m} -> {t}"
        for m, ts in _imports().items()
        if _layer(m) == "diagnostics"
        for t in ts
        if _layer(t) not in ("core", "diagnostics")
    )
    assert upward == []


def test_the_option_groups_import_no_command():
    upward = sorted(
        f"{m} -> {t}" for m, ts in _imports().items() if _layer(m) == "arguments" for t in ts if _layer(t) == "commands"
    )
    assert upward == []


def test_no_import_closes_a_cycle():
    graph = _imports()
    cycles, state = [], {}

    def visit(node, path):
        state[node] = "open"
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                cycles.append(" -> ".join([*path[path.index(nxt) :], nxt]))
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert cycles == []
