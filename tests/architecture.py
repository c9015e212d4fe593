"""The layout's rules, read from the source: which unit each module belongs to, what it imports.

A unit is a core package (`hmhe`, `sim`, `questionnaires`), a folder of `console/`, or one of
`console/`'s foundation modules. `LAYERS` lists them lowest first; a unit may import units of
lower layers only (never one of its own layer, never one above), Textual only inside
`console.tui`, and no module may reach itself through any chain of imports, at module level or
inside a function. `docs/architecture.md` draws the same picture.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("console", "hmhe", "sim", "questionnaires")

# Lowest first. Units of one layer are independent of each other.
LAYERS: tuple[frozenset[str], ...] = tuple(
    frozenset(layer)
    for layer in (
        {"hmhe", "sim", "questionnaires"},
        {"console.errors"},
        {"console.ids", "console.seeds", "console.display", "console.wording"},
        {"console.config"},
        {"console.store", "console.render"},
        {"console.input", "console.protocol", "console.plan"},
        {"console.behaviour"},
        {"console.export", "console.live", "console.run"},
        {"console.lineage", "console.sweep"},
        {"console.analysis"},
        {"console.tui"},
        {"console.commands"},
        {"console.cli"},
    )
)
# The cores' own rule (DESIGN.md): none imports another, and hmhe imports no physics.
CORE_FORBIDDEN = {"hmhe": {"pybullet"}}
TEXTUAL_UNIT = "console.tui"
# Old paths kept for one release (README): nothing but a lazy re-export of the new module.
COMPAT_SHIMS = {
    "console.app": "console.tui.app",
    "console.headless": "console.run.headless",
    "console.study": "console.plan.study_plan",
}


def module_name(path: Path, root: Path = ROOT) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def python_modules(root: Path = ROOT, packages: Iterable[str] = PACKAGES) -> dict[str, Path]:
    return {module_name(p, root): p for pkg in packages for p in sorted((root / pkg).rglob("*.py"))}


def imported_names(path: Path) -> set[str]:
    """Every absolute import in a file, anywhere in it; `from a import b` gives a and a.b."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
    return found


def import_graph(modules: Mapping[str, Path]) -> dict[str, set[str]]:
    """Module -> the project's modules it imports (the most specific module each name names)."""
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        targets = set()
        for imported in imported_names(path):
            if imported in modules and imported != name:
                targets.add(imported)
        # `from pkg import mod` names pkg and pkg.mod: keep only pkg.mod when mod is a module.
        graph[name] = {t for t in targets if not any(o.startswith(t + ".") for o in targets)}
    return graph


def unit_of(module: str) -> str:
    parts = module.split(".")
    return parts[0] if parts[0] != "console" else ".".join(parts[:2])


def layer_of(unit: str) -> int | None:
    return next((i for i, layer in enumerate(LAYERS) if unit in layer), None)


@dataclass(frozen=True)
class Violation:
    module: str
    rule: str

    def __str__(self) -> str:
        return f"{self.module}: {self.rule}"


def layer_violations(graph: Mapping[str, set[str]]) -> list[Violation]:
    found = []
    for module, targets in sorted(graph.items()):
        if module in COMPAT_SHIMS:
            continue
        unit = unit_of(module)
        rank = layer_of(unit)
        if rank is None:
            found.append(Violation(module, f"{unit} is in no layer"))
            continue
        for target in sorted(targets):
            other = unit_of(target)
            if other == unit:
                continue
            other_rank = layer_of(other)
            if other_rank is None or other_rank >= rank:
                found.append(Violation(module, f"imports {target} ({other}: not below {unit})"))
    return found


def textual_violations(modules: Mapping[str, Path]) -> list[Violation]:
    return [
        Violation(name, "imports Textual outside console.tui")
        for name, path in sorted(modules.items())
        if unit_of(name) != TEXTUAL_UNIT
        and any(i.split(".")[0] == "textual" for i in imported_names(path))
    ]


def core_violations(modules: Mapping[str, Path]) -> list[Violation]:
    return [
        Violation(name, f"imports {sorted(bad)}")
        for name, path in sorted(modules.items())
        if (bad := {i.split(".")[0] for i in imported_names(path)}
            & CORE_FORBIDDEN.get(unit_of(name), set()))
    ]  # fmt: skip


def cycles(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = counter
                counter += 1
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(graph.get(child, ())))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return found


def is_lazy_shim(path: Path, target: str) -> bool:
    """A shim holds a docstring, imports of importlib/typing/__future__, the target's name and a
    module `__getattr__`: no code of its own, and no import that runs when it is imported."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    allowed_imports = {"__future__", "importlib", "typing"}
    for node in tree.body:
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            continue
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
            if not set(names) <= allowed_imports:
                return False
        elif isinstance(node, ast.Assign):
            if not (isinstance(node.value, ast.Constant) and node.value.value == target):
                return False
        elif not (isinstance(node, ast.FunctionDef) and node.name == "__getattr__"):
            return False
    return True


# Sizes (issue 19): a module reads whole at about 400 lines, a function at about 60. Longer
# needs its reason written in it: a comment starting `# Long because` in the function's first lines
# (or in a module's first 30 lines, for the module).
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 60
SIZE_MARKER = "# Long because"
SIZED_PACKAGES = (*PACKAGES, "bench")


def _has_reason(lines: list[str], start: int, stop: int) -> bool:
    return any(SIZE_MARKER in line for line in lines[start:stop])


def oversized(root: Path = ROOT, packages: Iterable[str] = SIZED_PACKAGES) -> list[Violation]:
    """Modules over MAX_MODULE_LINES and functions over MAX_FUNCTION_LINES without a reason."""
    found = []
    for pkg in packages:
        for path in sorted((root / pkg).rglob("*.py")):
            text = path.read_text(encoding="utf-8")
            lines = text.splitlines()
            name = str(path.relative_to(root))
            if len(lines) > MAX_MODULE_LINES and not _has_reason(lines, 0, 30):
                found.append(Violation(name, f"{len(lines)} lines"))
            for node in ast.walk(ast.parse(text, filename=name)):
                if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                    continue
                length = (node.end_lineno or node.lineno) - node.lineno + 1
                first = node.body[0]  # the docstring, when there is one: the reason follows it
                reason_by = (first.end_lineno or first.lineno) + 2
                if length > MAX_FUNCTION_LINES and not _has_reason(
                    lines, node.lineno - 1, reason_by
                ):
                    found.append(Violation(f"{name}:{node.lineno} {node.name}", f"{length} lines"))
    return found
