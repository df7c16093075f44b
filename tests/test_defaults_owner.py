"""Every default has one owner (issue #32): the numbers that define windcam's defaults —
the clip length 2.7 s, the kept share 0.75, c_min 0.4, the detector's 0.35, SORT's
1 / 3 / 0.3 and the flow cap 4 px — appear in code only inside their config classes.

Scanned: the code tokens (not comments or docstrings) of ``src/windcam`` and
``benchmarks/``. Left out: ``windcam.sim``, whose numbers are the simulator's own physical
and look constants, not windcam's defaults; and the few uses below of the same number for
something else, each with its reason.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULTS = {"2.7", "0.75", "0.4", "0.35", ".35", ".4", ".75"}
#: keyword arguments that restate SORT's or the flow channel's defaults wherever they appear
RESTATED = re.compile(r"\b(max_age\s*=\s*1|min_hits\s*=\s*3|iou_threshold\s*=\s*0?\.3|cap_px\s*=\s*4(\.0)?)\b")
#: (path relative to the root, number): the same number meaning something else
OTHER_MEANING = {
    ("src/windcam/evaluate/plots.py", "0.35"): "a scatter plot's marker alpha",
    ("src/windcam/detect/draw.py", "0.35"): "the smallest label font scale (detect.draw.text_size)",
    ("src/windcam/estimate/report.py", "0.35"): "the smallest label font scale",
    ("src/windcam/inspect/campaign.py", "0.35"): "a realism range measured on real trees (issue #9)",
    ("src/windcam/inspect/campaign.py", "0.4"): "a realism range measured on real trees (issue #9)",
    ("benchmarks/detector/prepare.py", "0.4"): "augmentation probabilities and ranges of the detector's recipe",
    ("benchmarks/bench_build.py", "0.4"): "the frequency of a synthetic test motion, Hz",
    ("benchmarks/estimate/phase2.py", "0.4"): "a point of the c_min sweep grid (0.3–0.7)",
    ("benchmarks/motion/conditions.py", "0.4"): "a capture condition's noise flicker",
    ("src/windcam/bench/seed_numbers.py", "0.75"): "a figure the seed published (Table 5.1)",
}


#: a help or message text that spells a default out
HELP = re.compile(r"default (2\.7|0\.75|0\.4|0\.35)\b")


def _other_meaning(rel: str, number: str) -> bool:
    return any(rel == r and float(number) == float(n) for r, n in OTHER_MEANING)


def _files() -> list[Path]:
    src = [p for p in (ROOT / "src" / "windcam").rglob("*.py") if "sim" not in p.relative_to(ROOT / "src").parts]
    return sorted(src + list((ROOT / "benchmarks").rglob("*.py")))


def _config_lines(tree: ast.Module) -> set[int]:
    """Lines inside a pydantic config class (a class whose bases name StageConfig or BaseModel)."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef) and any(ast.unparse(b).split(".")[-1] in ("StageConfig", "BaseModel")
                                                  for b in node.bases):
            lines.update(range(node.lineno, (node.end_lineno or node.lineno) + 1))
    return lines


def second_owners(path: Path, rel: str) -> list[str]:
    """``rel:line: text`` for each code use of a default outside a config class."""
    text = path.read_text()
    tree = ast.parse(text)
    inside = _config_lines(tree)
    docstrings = {node.body[0].value.lineno for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
    found = []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        line = tok.start[0]
        if line in inside:
            continue
        number = tok.type == tokenize.NUMBER and tok.string in DEFAULTS and not _other_meaning(rel, tok.string)
        in_help = tok.type == tokenize.STRING and line not in docstrings and HELP.search(tok.string) is not None
        if number or in_help:
            found.append(f"{rel}:{line}: {tok.line.strip()}")
    for k, line_text in enumerate(text.splitlines(), 1):
        if k not in inside and RESTATED.search(line_text.split("#")[0]):
            found.append(f"{rel}:{k}: {line_text.strip()}")
    return found


def test_defaults_have_one_owner():
    found = [hit for p in _files() for hit in second_owners(p, str(p.relative_to(ROOT)))]
    assert not found, "defaults restated outside their config classes:\n" + "\n".join(found)


def test_the_scan_can_fail(tmp_path: Path):
    bad = tmp_path / "bad.py"
    bad.write_text('"""Doc 0.35."""\nfrom pydantic import BaseModel\n\n\nclass C(BaseModel):\n'
                   '    c_min: float = 0.4\n\n\ndef f(conf=0.35):  # 2.7 in a comment\n    return Sort(max_age=1)\n\n\n'
                   'HELP = "(default 0.35)"\n')
    hits = second_owners(bad, "bad.py")
    assert [h.split(":")[1] for h in hits] == ["9", "13", "10"], hits
