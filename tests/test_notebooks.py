"""The notebooks run: their code cells are executed in order in one namespace
(nbformat/nbclient are not dependencies; the cells use no IPython magics), with
``TINY = True`` set first (notebooks that train read it to stay short)."""

import json
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).parents[1] / "notebooks").glob("*.ipynb"))
CHECKS = {  # what each notebook must have produced
    "01_compose_a_chain.ipynb": lambda ns: ns["mapped_cells"](ns["gt"]) and ns["steps"] == [
        0, 1] and ns["owns_state"],
    "02_train_a_policy.ipynb": lambda ns: ns["report"]["episodes"] == 2 and len(
        ns["history"]) == ns["ITERATIONS"] and bool(ns["out"]["loss_objective"].isfinite()),
}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs(path):
    cells = json.loads(path.read_text())["cells"]
    namespace: dict = {"__name__": "__notebook__", "TINY": True}
    for i, cell in enumerate(cells):
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), f"{path.name}[{i}]", "exec"), namespace)
    assert CHECKS[path.name](namespace)
