"""The headline figures of the docs, from one file: ``docs/numbers.json``.

A figure in README.md or any page under docs/ is written as
``<!-- n:KEY -->VALUE<!-- /n -->`` (the comments do not show when the page is rendered).
``--write`` rewrites every such VALUE from the JSON; without it the script lists the
copies that disagree with it and exits 1 (``tests/test_docs.py`` runs that check).

    python docs/numbers.py            # check
    python docs/numbers.py --write    # rewrite the copies from docs/numbers.json
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NUMBERS = ROOT / "docs" / "numbers.json"
MARK = re.compile(r"<!-- n:(?P<key>[a-z0-9_.]+) -->(?P<value>.*?)<!-- /n -->")


def pages() -> list[Path]:
    """README.md and every Markdown page under docs/."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def load() -> dict[str, str]:
    """Key → value as printed."""
    data = json.loads(NUMBERS.read_text())
    return {k: v["value"] for k, v in data.items() if not k.startswith("_")}


def problems(numbers: dict[str, str]) -> list[str]:
    """Each copy that disagrees with the JSON or names an unknown key, as ``page: what``."""
    found = []
    for page in pages():
        for m in MARK.finditer(page.read_text()):
            key, value = m["key"], m["value"]
            if key not in numbers:
                found.append(f"{page.relative_to(ROOT)}: unknown figure {key!r}")
            elif value != numbers[key]:
                found.append(f"{page.relative_to(ROOT)}: {key} reads {value!r}, "
                             f"docs/numbers.json says {numbers[key]!r}")
    return found


def write(numbers: dict[str, str]) -> None:
    """Rewrite every copy of a known key from the JSON."""
    for page in pages():
        text = page.read_text()
        new = MARK.sub(lambda m: (f"<!-- n:{m['key']} -->{numbers.get(m['key'], m['value'])}<!-- /n -->"), text)
        if new != text:
            page.write_text(new)


def main(argv: list[str]) -> int:
    numbers = load()
    if "--write" in argv:
        write(numbers)
    bad = problems(numbers)
    for line in bad:
        print(line, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
