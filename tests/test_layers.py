"""Lower layers never import higher ones (model < solvers < protocols < observables < analysis < io)."""
import ast
from pathlib import Path

import jamrepro

LAYERS = ["model", "solvers", "protocols", "observables", "analysis", "io"]


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 2 and node.module:
            yield node.module.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module and \
                node.module.startswith("jamrepro."):
            yield node.module.split(".")[1]


def test_layering():
    root = Path(jamrepro.__file__).parent
    bad = []
    for rank, layer in enumerate(LAYERS):
        for f in (root / layer).glob("*.py"):
            for dep in _imports(f):
                if dep in LAYERS and LAYERS.index(dep) > rank:
                    bad.append(f"{layer}/{f.name} imports {dep}")
    assert not bad, bad
