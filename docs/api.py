"""Write ``docs/api.md``: the public API of the inference packages, from their docstrings.

Reads the source (no import: nothing heavy is loaded) of ``clips``, ``features``,
``detect``, ``track``, ``estimate`` and ``models``; for each public module (its name does
not start with ``_``) every public class, method and function (``__all__`` where the module
has one, else every name without a leading underscore), with its signature and its
numpydoc docstring rendered as Markdown. ``tests/test_docs.py`` checks that the committed
file is what this script writes.

    python docs/api.py            # rewrite docs/api.md
    python docs/api.py --check    # exit 1 if docs/api.md is not up to date
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "windcam"
OUT = ROOT / "docs" / "api.md"
PACKAGES = ("clips", "features", "detect", "track", "estimate", "models")
SECTION = re.compile(r"^(?P<title>[A-Z][A-Za-z ]+)\n-{3,}\n", re.M)
ITEM = re.compile(r"^(?P<name>[*\w, .\[\]]+?)\s*:\s*(?P<type>.*)$")


def _public(tree: ast.Module) -> set[str] | None:
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            return {e.value for e in getattr(node.value, "elts", []) if isinstance(e, ast.Constant)}
    return None


def _signature(fn: ast.FunctionDef, *, method: bool) -> str:
    args = fn.args
    if method and args.args and args.args[0].arg in ("self", "cls"):
        args = ast.arguments(posonlyargs=args.posonlyargs, args=args.args[1:], vararg=args.vararg,
                             kwonlyargs=args.kwonlyargs, kw_defaults=args.kw_defaults, kwarg=args.kwarg,
                             defaults=args.defaults[-len(args.args) + 1:] if len(args.defaults) >= len(args.args)
                             else args.defaults)
    text = ast.unparse(args)
    returns = f" -> {ast.unparse(fn.returns)}" if fn.returns is not None else ""
    return f"{fn.name}({text}){returns}"


def _numpydoc(doc: str) -> str:
    """numpydoc sections as Markdown: a bold title, one bullet per parameter."""
    parts = SECTION.split(doc)
    out = [parts[0].strip()]
    for title, body in zip(parts[1::2], parts[2::2], strict=True):
        out.append(f"**{title.strip()}**")
        lines: list[str] = []
        listed = title.strip() in ("Parameters", "Returns", "Yields", "Raises", "Attributes", "Other Parameters")
        for line in body.rstrip().splitlines():
            m = ITEM.match(line) if listed and line and not line.startswith(" ") else None
            if m:
                lines.append(f"- `{m['name'].strip()}` : {m['type'].strip()}".rstrip(" :"))
            elif listed and line and not line.startswith(" "):  # a Returns entry without a name
                lines.append(f"- {line.strip()}")
            elif line.startswith(" ") and lines and lines[-1].startswith("- "):
                lines[-1] += (" — " if " — " not in lines[-1] else " ") + line.strip()
            else:
                lines.append(line.strip())
        out.append("\n".join(lines).strip())
    return "\n\n".join(p for p in out if p)


def _module_doc(path: Path, dotted: str) -> list[str]:
    tree = ast.parse(path.read_text())
    public = _public(tree)
    keep = (lambda n: n in public) if public is not None else (lambda n: not n.startswith("_"))
    blocks: list[str] = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and keep(node.name):
            blocks.append(f"### `{_signature(node, method=False)}`\n\n{_numpydoc(ast.get_docstring(node) or '')}")
        elif isinstance(node, ast.ClassDef) and keep(node.name):
            bases = ", ".join(ast.unparse(b) for b in node.bases)
            blocks.append(f"### class `{node.name}`" + (f" ({bases})" if bases else "")
                          + f"\n\n{_numpydoc(ast.get_docstring(node) or '')}")
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("_"):
                    prop = any(isinstance(d, ast.Name) and d.id == "property" for d in item.decorator_list)
                    head = f"`{node.name}.{item.name}`" + (" (property)" if prop else "") if prop \
                        else f"`{node.name}.{_signature(item, method=True)}`"
                    blocks.append(f"#### {head}\n\n{_numpydoc(ast.get_docstring(item) or '')}")
    if not blocks:
        return []
    summary = (ast.get_docstring(tree) or "").split("\n\n")[0].replace("\n", " ")
    return [f"## `{dotted}`\n\n{summary}".rstrip(), *blocks]


def _needs(fn: ast.FunctionDef) -> tuple[bool, bool]:
    """Whether a function needs a Parameters and a Returns/Yields section."""
    args = [a.arg for a in fn.args.args + fn.args.kwonlyargs if a.arg not in ("self", "cls")]
    returns = fn.returns is not None and not (isinstance(fn.returns, ast.Constant) and fn.returns.value is None)
    return bool(args or fn.args.vararg or fn.args.kwarg), returns


def undocumented() -> list[str]:
    """``file:line name`` of each public function or method of the packages whose docstring
    lacks a numpydoc ``Parameters`` section (it takes arguments) or a ``Returns`` / ``Yields``
    section (it returns something); properties are left out."""
    missing = []
    for pkg in PACKAGES:
        for path in sorted((SRC / pkg).glob("*.py")):
            if path.name.startswith("_") and path.name != "__init__.py":
                continue
            tree = ast.parse(path.read_text())
            fns: list[tuple[str, ast.FunctionDef]] = [(n.name, n) for n in tree.body if isinstance(n, ast.FunctionDef)]
            for cls in (n for n in tree.body if isinstance(n, ast.ClassDef) and not n.name.startswith("_")):
                fns += [(f"{cls.name}.{m.name}", m) for m in cls.body if isinstance(m, ast.FunctionDef)
                        and not any(isinstance(d, ast.Name) and d.id == "property" for d in m.decorator_list)]
            for name, fn in fns:
                if name.split(".")[-1].startswith("_"):
                    continue
                doc = ast.get_docstring(fn) or ""
                need_p, need_r = _needs(fn)
                if (need_p and "Parameters\n" not in doc) or (need_r and not re.search(r"(Returns|Yields)\n", doc)):
                    missing.append(f"{path.relative_to(ROOT)}:{fn.lineno} {name}")
    return missing


def render() -> str:
    """The whole of ``docs/api.md``."""
    text = ["# API reference", "",
            "The public functions and classes of the inference packages, from their docstrings "
            "(`python docs/api.py` writes this page; do not edit it by hand). Shapes are NumPy's; "
            "boxes are `x1, y1, x2, y2` in pixels of the frame they were found in; times are seconds "
            "unless a name says `_utc`.", ""]
    for pkg in PACKAGES:
        for path in sorted((SRC / pkg).glob("*.py")):
            if path.name.startswith("_") and path.name != "__init__.py":
                continue
            dotted = f"windcam.{pkg}" + ("" if path.name == "__init__.py" else f".{path.stem}")
            text.extend(b + "\n" for b in _module_doc(path, dotted))
    return "\n".join(text).rstrip() + "\n"


def main(argv: list[str]) -> int:
    new = render()
    if "--check" in argv:
        if not OUT.is_file() or OUT.read_text() != new:
            print("docs/api.md is out of date: run python docs/api.py", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(new)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
