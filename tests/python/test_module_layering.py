"""No import circles inside a crate or the Python package (issue 21): no two modules import each
other, directly or around a loop. Rust: `crate::module` paths outside comments, with the names the
crate root re-exports resolved to the module they come from. Python: top-level
`import regrasp.x` / `from regrasp.x import` statements (imports inside functions are deferred on
purpose and do not count)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def _rust_graph(src: Path) -> dict[str, set[str]]:
    root_file = src / "lib.rs" if (src / "lib.rs").exists() else src / "main.rs"
    reexports: dict[str, str] = {}
    root_text = root_file.read_text()
    for m in re.finditer(r"pub use (\w+)::\{([^}]*)\};", root_text):
        for name in re.findall(r"\w+", m.group(2)):
            reexports[name] = m.group(1)
    for m in re.finditer(r"pub use (\w+)::(\w+);", root_text):
        reexports[m.group(2)] = m.group(1)
    graph: dict[str, set[str]] = {}
    for path in src.rglob("*.rs"):
        top = path.relative_to(src).parts[0].removesuffix(".rs")
        if top in ("lib", "main"):
            continue
        code = "\n".join(
            line for line in path.read_text().splitlines() if not line.lstrip().startswith("//")
        )
        names = set(re.findall(r"crate::(\w+)", code))
        for group in re.findall(r"crate::\{([^}]*)\}", code):
            names |= set(re.findall(r"(?:^|,)\s*(\w+)", group))
        graph.setdefault(top, set()).update(reexports.get(n, n) for n in names)
    return {k: {v for v in vs if v in graph and v != k} for k, vs in graph.items()}


def test_no_import_circles_inside_a_rust_crate():
    crates = sorted(p for p in (ROOT / "crates").iterdir() if (p / "src").is_dir())
    crates.append(ROOT / "python" / "native")
    assert len(crates) >= 6
    found = {c.name: _cycles(_rust_graph(c / "src")) for c in crates}
    assert all(not cycles for cycles in found.values()), found


def test_no_import_circles_inside_the_python_package():
    package = ROOT / "python" / "regrasp"
    graph: dict[str, set[str]] = {}
    for path in package.glob("*.py"):
        tree = ast.parse(path.read_text())
        deps: set[str] = set()
        for node in tree.body:  # top level only
            module = node.module if isinstance(node, ast.ImportFrom) else None
            if module and module.startswith("regrasp."):
                deps.add(module.split(".")[1])
            elif isinstance(node, ast.Import):
                deps |= {a.name.split(".")[1] for a in node.names if a.name.startswith("regrasp.")}
        graph[path.stem] = deps
    graph = {k: {v for v in vs if v in graph and v != k} for k, vs in graph.items()}
    assert _cycles(graph) == []


def test_the_checker_finds_a_circle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
