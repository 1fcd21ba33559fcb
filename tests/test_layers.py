"""Lower layers never import higher ones:
model < geometry < solvers < observables < protocols < analysis < io < pipeline."""
import ast
from pathlib import Path

import jamrepro

LAYERS = ["model", "geometry", "solvers", "observables", "protocols", "analysis", "io", "pipeline"]


def _imports(path: Path, layer: str):
    """The top-level jamrepro names (layers, or the package facade "") a module imports."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 2:
            if node.module:
                yield node.module.split(".")[0]
            else:                                      # from .. import x
                for alias in node.names:
                    yield alias.name if alias.name in LAYERS else ""
        elif isinstance(node, ast.ImportFrom) and node.level == 1 and node.module is None:
            for alias in node.names:                   # from . import x: same layer
                yield layer
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module and \
                (node.module == "jamrepro" or node.module.startswith("jamrepro.")):
            parts = node.module.split(".")
            yield parts[1] if len(parts) > 1 else ""
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "jamrepro" or alias.name.startswith("jamrepro."):
                    parts = alias.name.split(".")
                    yield parts[1] if len(parts) > 1 else ""


def layer_violations(root: Path) -> list[str]:
    bad = []
    for rank, layer in enumerate(LAYERS):
        for f in sorted((root / layer).glob("*.py")):
            for dep in _imports(f, layer):
                if dep == "":
                    bad.append(f"{layer}/{f.name} imports the package facade (which imports every layer)")
                elif dep in LAYERS and LAYERS.index(dep) > rank:
                    bad.append(f"{layer}/{f.name} imports {dep}")
    return bad


def test_layering():
    root = Path(jamrepro.__file__).parent
    assert sorted(p.name for p in root.iterdir() if (p / "__init__.py").exists()) == sorted(LAYERS)
    assert not layer_violations(root), layer_violations(root)


def test_layer_check_catches_upward_imports(tmp_path):
    """Each form of an upward import, planted in a copy of the package, is reported."""
    import shutil
    root = tmp_path / "jamrepro"
    shutil.copytree(Path(jamrepro.__file__).parent, root, ignore=shutil.ignore_patterns("__pycache__"))
    assert not layer_violations(root)
    for line in ("from ..observables import contacts", "from ..io.netcdf import write_atomic",
                 "from .. import __version__", "import jamrepro.analysis.fits", "from jamrepro import Box"):
        target = root / "solvers" / "fire.py"
        original = target.read_text()
        target.write_text(original + "\n" + line + "\n")
        assert layer_violations(root), line
        target.write_text(original)
