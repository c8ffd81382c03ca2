"""What `pip install .` brings is what poise imports at module level (the extras are imported lazily).

The README's first command installs poise without the test extras: a module
that imported a test-only package at its top (scipy once did, through
`poise.epsac.gain`) broke `poise reproduce` on a fresh machine while every
test passed.
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Import names of distributions whose names differ.
IMPORT_NAMES = {"pyyaml": "yaml"}


def _base_dependencies() -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = {re.split(r"[<>=!\[ ;]", spec, maxsplit=1)[0].lower() for spec in project["dependencies"]}
    return {IMPORT_NAMES.get(name, name) for name in names}


def _module_level_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    found = set()
    for node in tree.body:  # module level only: imports inside functions serve the optional extras
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


def test_every_module_level_import_is_the_standard_library_poise_or_a_base_dependency() -> None:
    allowed = _base_dependencies() | set(sys.stdlib_module_names) | {"poise"}
    offenders = {f"{path.relative_to(ROOT)}: {name}" for path in (ROOT / "src" / "poise").rglob("*.py")
                 for name in _module_level_imports(path) if name not in allowed}
    assert not offenders, sorted(offenders)
