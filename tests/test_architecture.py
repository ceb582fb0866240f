"""Import layering (STYLE.md): cli -> algos -> envs -> core; core never imports envs or algos."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the package of the file
                pkg = _package(path).split(".")
                base = pkg[: len(pkg) - node.level + 1]
                names.add(".".join(base + ([node.module] if node.module else [])))
            elif node.module:
                names.add(node.module)
    return names


def _package(path: Path) -> str:
    rel = path.relative_to(ROOT)
    top = {"cogwam_rl": "cogwam_rl", "envs": "cogwam_rl.envs", "algos": "cogwam_rl.algos"}[rel.parts[0]]
    parts = [top, *rel.parts[1:-1]]
    return ".".join(parts)


def _files(folder: str) -> list[Path]:
    return sorted((ROOT / folder).rglob("*.py"))


def test_core_never_imports_envs_or_algos():
    for path in _files("cogwam_rl"):
        if path.name == "cli.py":
            continue
        bad = {n for n in _imports(path) if n.startswith(("cogwam_rl.envs", "cogwam_rl.algos"))}
        assert not bad, f"{path.relative_to(ROOT)} imports {bad}"


def test_envs_never_imports_algos():
    for path in _files("envs"):
        bad = {n for n in _imports(path) if n.startswith("cogwam_rl.algos")}
        assert not bad, f"{path.relative_to(ROOT)} imports {bad}"


def test_no_top_level_envs_or_algos_package_imported():
    for folder in ("cogwam_rl", "envs", "algos", "tests"):
        for path in _files(folder):
            bad = {n for n in _imports(path) if n.split(".")[0] in ("envs", "algos")}
            assert not bad, f"{path.relative_to(ROOT)} imports {bad}: use cogwam_rl.envs / cogwam_rl.algos"


def test_files_stay_small():
    for folder in ("cogwam_rl", "envs", "algos"):
        for path in _files(folder):
            assert len(path.read_text().splitlines()) <= 500, f"{path.relative_to(ROOT)} exceeds 500 lines"
