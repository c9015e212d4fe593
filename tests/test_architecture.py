"""The architecture's contract, checked on the source: layers import downward only, only
`console.tui` imports Textual, the cores stay apart, and no import circle exists anywhere."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.architecture import (
    COMPAT_SHIMS,
    LAYERS,
    ROOT,
    core_violations,
    cycles,
    import_graph,
    is_lazy_shim,
    layer_of,
    layer_violations,
    oversized,
    python_modules,
    textual_violations,
    unit_of,
)

MODULES = python_modules()
GRAPH = import_graph(MODULES)


def test_every_module_is_in_a_layer() -> None:
    homeless = {
        m for m in MODULES if m not in {*COMPAT_SHIMS, "console"} and layer_of(unit_of(m)) is None
    }
    assert homeless == set()
    assert sum(len(layer) for layer in LAYERS) == len(set().union(*LAYERS))  # one layer each


def test_layers_import_downward_only() -> None:
    assert [str(v) for v in layer_violations(GRAPH) if v.module != "console"] == []


def test_only_the_tui_imports_textual() -> None:
    assert [str(v) for v in textual_violations(MODULES)] == []
    assert any(m.startswith("console.tui.") for m in MODULES)


def test_no_screen_or_widget_imports_the_app() -> None:
    offenders = [
        m for m in MODULES
        if m.startswith(("console.tui.screens.", "console.tui.widgets."))
        and "console.tui.app" in GRAPH[m]
    ]  # fmt: skip
    assert offenders == []
    assert any(t.startswith("console.tui.screens.") for t in GRAPH["console.tui.app"])


def test_the_cores_import_nothing_forbidden() -> None:
    assert [str(v) for v in core_violations(MODULES)] == []


def test_no_import_circle_anywhere() -> None:
    assert cycles(GRAPH) == []


@pytest.mark.parametrize(("old", "new"), sorted(COMPAT_SHIMS.items()))
def test_old_paths_are_lazy_re_exports(old: str, new: str) -> None:
    assert is_lazy_shim(MODULES[old], new)
    assert new in MODULES


def test_old_paths_still_give_the_names_labs_use() -> None:
    from console.headless import run_session
    from console.run.headless import run_session as moved
    from console.study import StudyPlan

    assert run_session is moved
    assert StudyPlan.__module__ == "console.plan.study_plan"


# The checker itself: each rule must see a violation of it, in a tree made for the purpose.
def _tree(tmp_path: Path, files: dict[str, str]) -> dict[str, Path]:
    for rel, text in files.items():
        path = tmp_path / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return python_modules(tmp_path, ["console", "hmhe"])


def test_checker_sees_textual_outside_the_tui(tmp_path: Path) -> None:
    modules = _tree(
        tmp_path,
        {
            "console/render/scene.py": "def f():\n    from textual.widget import Widget\n",
            "console/tui/app.py": "import textual.app\n",
        },
    )
    assert [v.module for v in textual_violations(modules)] == ["console.render.scene"]


def test_checker_sees_an_upward_import_and_a_same_layer_import(tmp_path: Path) -> None:
    modules = _tree(
        tmp_path,
        {
            "console/store/files.py": "from console.protocol.steps import Step\n",
            "console/protocol/steps.py": "from console.plan.study_plan import Plan\n",
            "console/plan/study_plan.py": "import console.store.files\n",
        },
    )
    found = {v.module for v in layer_violations(import_graph(modules))}
    assert found == {"console.store.files", "console.protocol.steps"}


def test_checker_sees_a_circle_through_a_function_level_import(tmp_path: Path) -> None:
    modules = _tree(
        tmp_path,
        {
            "console/run/a.py": "from console.run import b\n",
            "console/run/b.py": "def f():\n    import console.run.c\n",
            "console/run/c.py": "from console.run.a import x\n",
            "console/run/d.py": "from console.run.a import x\n",
        },
    )
    assert cycles(import_graph(modules)) == [["console.run.a", "console.run.b", "console.run.c"]]


def test_checker_sees_pybullet_in_hmhe(tmp_path: Path) -> None:
    modules = _tree(tmp_path, {"hmhe/som.py": "import pybullet as p\n"})
    assert [v.module for v in core_violations(modules)] == ["hmhe.som"]


def test_checker_refuses_a_shim_that_runs_code(tmp_path: Path) -> None:
    shim = tmp_path / "shim.py"
    shim.write_text('"""x"""\nfrom console.run.headless import *\n')
    assert not is_lazy_shim(shim, "console.run.headless")
    assert is_lazy_shim(ROOT / "console" / "headless.py", "console.run.headless")


def test_modules_and_functions_are_small_or_say_why() -> None:
    assert [str(v) for v in oversized()] == []


def test_size_checker_sees_a_long_function_without_a_reason(tmp_path: Path) -> None:
    body = "".join(f"    x{i} = {i}\n" for i in range(70))
    (tmp_path / "console").mkdir()
    (tmp_path / "console" / "long.py").write_text(
        f"def bare():\n{body}\n\ndef said():\n    # Long because it is a table.\n{body}"
    )
    found = [v.module for v in oversized(tmp_path, ["console"])]
    assert found == ["console/long.py:1 bare"]
