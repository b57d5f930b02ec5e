"""No executable data format anywhere in the waa package: recorded data is read as data."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "waa"
#: Modules whose loaders run code from the bytes they read.
BANNED_MODULES = {"pickle", "cPickle", "_pickle", "marshal", "shelve", "dill", "cloudpickle", "joblib", "jsonpickle"}
#: Calls that read an executable format whatever their arguments.
BANNED_CALLS = {"yaml.unsafe_load", "yaml.full_load", "yaml.load_all", "pandas.read_pickle", "pd.read_pickle"}
SAFE_YAML_LOADERS = {"SafeLoader", "CSafeLoader", "yaml.SafeLoader", "yaml.CSafeLoader"}


def _name(node: ast.AST) -> str:
    """Dotted name of an expression (``np.load``), or ``""``."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = _name(node.value)
        return f"{base}.{node.attr}" if base else ""
    return ""


def _kw(call: ast.Call, name: str) -> ast.AST | None:
    return next((k.value for k in call.keywords if k.arg == name), None)


def findings(source: str, where: str = "<src>") -> list[str]:
    """Every use of an executable format in ``source``: ``where:line: what``."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import | ast.ImportFrom):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            for m in mods:
                if m.split(".")[0] in BANNED_MODULES:
                    out.append(f"{where}:{node.lineno}: imports {m}")
        if not isinstance(node, ast.Call):
            continue
        fn = _name(node.func)
        if fn in BANNED_CALLS:
            out.append(f"{where}:{node.lineno}: calls {fn}")
        elif fn in ("yaml.load",):
            loader = _kw(node, "Loader") or (node.args[1] if len(node.args) > 1 else None)
            if loader is None or _name(loader) not in SAFE_YAML_LOADERS:
                out.append(f"{where}:{node.lineno}: yaml.load without a safe loader")
        elif fn in ("np.load", "numpy.load"):
            flag = _kw(node, "allow_pickle")
            if flag is not None and not (isinstance(flag, ast.Constant) and flag.value is False):
                out.append(f"{where}:{node.lineno}: np.load with allow_pickle other than False")
        elif fn == "torch.load":
            flag = _kw(node, "weights_only")
            if not (isinstance(flag, ast.Constant) and flag.value is True):
                out.append(f"{where}:{node.lineno}: torch.load without weights_only=True")
        elif fn in ("eval", "exec"):
            out.append(f"{where}:{node.lineno}: calls {fn}")
    return out


def test_the_package_uses_no_executable_format():
    """No pickle / marshal / shelve, no unsafe yaml, no pickled numpy arrays, no torch.load of code, no eval."""
    found = [f for p in sorted(PACKAGE.rglob("*.py")) for f in findings(p.read_text(), str(p.relative_to(PACKAGE)))]
    assert not found, "\n".join(found)


@pytest.mark.parametrize(
    "snippet",
    [
        "import pickle",
        "from marshal import loads",
        "import shelve as s",
        "import yaml\nyaml.load(text)",
        "import yaml\nyaml.load(text, Loader=yaml.Loader)",
        "import yaml\nyaml.unsafe_load(text)",
        "import numpy as np\nnp.load(p, allow_pickle=True)",
        "import torch\ntorch.load(p)",
        "import torch\ntorch.load(p, weights_only=False)",
        "eval(text)",
    ],
)
def test_the_check_sees_each_executable_format(snippet):
    """Each banned use is found (so the package test's silence means something)."""
    assert findings(snippet)


@pytest.mark.parametrize(
    "snippet",
    [
        "import yaml\nyaml.safe_load(text)",
        "import yaml\nyaml.load(text, Loader=yaml.SafeLoader)",
        "import numpy as np\nnp.load(p, allow_pickle=False)",
        "import torch\ntorch.load(p, weights_only=True)",
    ],
)
def test_safe_loaders_pass(snippet):
    """The safe forms are not flagged."""
    assert not findings(snippet)
