"""Provenance of the shipped models: a ``<file>.provenance.json`` beside every file under
``src/windcam/assets`` (git commit, the command and recipe files that made it, a digest of
its training data, its sha256). ``tests/models/test_provenance.py`` checks the digests.

    python benchmarks/provenance.py                      # every asset, as committed
    python benchmarks/provenance.py motion OUT/           # after rebuilding one (benchmarks/rebuild.sh)
    python benchmarks/provenance.py --into DIR            # the records into DIR, not beside the assets

Without ``OUT/`` the record of an existing file names the commit that last changed it, and
its data digest is that of its *recipe* at that commit (the data is rendered from those
files with fixed seeds; the data itself was not kept). With ``OUT/`` (a rebuild) the
commit is HEAD and the digest is that of the training data in ``OUT/``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "src" / "windcam" / "assets"

#: name → (files under assets, the rebuild command, its recipe files, the training data in OUT/)
RECIPES: dict[str, dict] = {
    "detector": {
        "files": ["detector/tree-yolov8n.pt", "detector/tree-yolov8n.onnx"],
        "command": "bash benchmarks/rebuild.sh detector OUT/",
        "recipe": ["benchmarks/detector/run.sh", "benchmarks/detector/prepare.py",
                   *(f"benchmarks/detector/sim_{n}.yaml" for n in "ABCDEUV")],
        "data": "data/images",
    },
    "motion": {
        "files": ["motion/motion-cnn-grey.safetensors", "motion/motion-cnn-grey.onnx"],
        "command": "bash benchmarks/rebuild.sh motion OUT/",
        "recipe": ["benchmarks/motion/run.sh", "benchmarks/motion/sim.yaml", "benchmarks/motion/dataset.yaml",
                   "benchmarks/motion/train.yaml"],
        "data": "dataset",
    },
    "capture": {  # the base motion-cnn of run.sh, fine-tuned on the cheap-camera campaign
        "files": ["motion/motion-cnn.safetensors", "motion/motion-cnn.onnx"],
        "command": "bash benchmarks/rebuild.sh capture OUT/",
        "recipe": ["benchmarks/motion/run_capture.sh", "benchmarks/motion/sim_capture.yaml",
                   "benchmarks/motion/sim_capture_2024.yaml", "benchmarks/motion/dataset_capture.yaml",
                   "benchmarks/motion/train_capture.yaml", "benchmarks/motion/run.sh", "benchmarks/motion/sim.yaml",
                   "benchmarks/motion/dataset.yaml", "benchmarks/motion/train.yaml"],
        "data": "dataset",
    },
    "moving": {
        "files": ["motion/motion-cnn-moving.safetensors", "motion/motion-cnn-moving.onnx"],
        "command": "bash benchmarks/rebuild.sh moving OUT/",
        "recipe": ["benchmarks/motion/run_moving.sh", "benchmarks/motion/train_eval.sh",
                   "benchmarks/motion/sim.yaml", "benchmarks/motion/sim_vehicle.yaml",
                   "benchmarks/motion/crown_tracks.py", "benchmarks/motion/dataset_moving.yaml",
                   "benchmarks/motion/train_moving.yaml"],
        "data": "dataset",
    },
    "gbm": {  # the default reader: gradient-boosted trees on crown motion statistics
        "files": ["motion/motion-gbm.safetensors"],
        "command": "bash benchmarks/rebuild.sh gbm OUT/",
        "recipe": ["benchmarks/motion/run_gbm.sh", "benchmarks/motion/gbm_reader.py",
                   *(f"benchmarks/motion/sim_gbm_{n}.yaml" for n in ("ordinary_a", "ordinary_b", "storm", "cheap",
                                                                     "cheap_storm", "palms", "ordinary_c", "cheap_b",
                                                                     "calibration")),
                   "benchmarks/estimate/reader.py", "src/windcam/features/crown_motion.py",
                   "src/windcam/models/gbm.py"],
        "data": "features",
    },
}


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True, text=True).stdout.strip()


def _recipe_digest(files: list[str], commit: str) -> dict[str, str]:
    """sha256 of each recipe file as it was at ``commit`` (missing there: not recorded)."""
    out = {}
    for f in files:
        try:
            text = subprocess.run(["git", "show", f"{commit}:{f}"], cwd=ROOT, check=True,
                                  capture_output=True).stdout
        except subprocess.CalledProcessError:
            continue
        out[f] = hashlib.sha256(text).hexdigest()
    return out


def data_digest(folder: Path) -> dict:
    """One sha256 over the sorted relative paths and sha256s of every file in ``folder``."""
    files = sorted(p for p in folder.rglob("*") if p.is_file())
    h = hashlib.sha256()
    for p in files:
        h.update(f"{p.relative_to(folder).as_posix()}\t{sha256_file(p)}\n".encode())
    return {"sha256": h.hexdigest(), "files": len(files), "what": f"every file of the training data ({folder.name}/)"}


def record(name: str, out: Path | None = None, into: Path | None = None) -> list[Path]:
    """Write the provenance of asset ``name``'s files (beside each, or into the folder
    ``into``); returns the JSON paths."""
    spec = RECIPES[name]
    written = []
    for rel in spec["files"]:
        path = ASSETS / rel
        commit = _git("rev-parse", "HEAD") if out is not None else _git("log", "-1", "--format=%H", "--",
                                                                          str(path.relative_to(ROOT)))
        recipe = _recipe_digest(spec["recipe"], commit)
        if out is not None:
            data = data_digest(out / spec["data"])
        else:
            h = hashlib.sha256("".join(f"{k}\t{v}\n" for k, v in sorted(recipe.items())).encode()).hexdigest()
            data = {"sha256": h, "what": "the recipe files above at that commit (the data is rendered from them "
                                         "with fixed seeds; the rendered data was not kept)"}
        doc = {"file": rel, "sha256": sha256_file(path), "bytes": path.stat().st_size, "git_commit": commit,
               "command": spec["command"], "recipe": recipe, "training_data": data}
        target = (into or path.parent) / (path.name + ".provenance.json")
        target.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        written.append(target)
    return written


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("name", nargs="?", choices=sorted(RECIPES), help="one asset (default: all, as committed)")
    ap.add_argument("out", nargs="?", type=Path, help="the rebuild's OUT/ folder (its training data is digested)")
    ap.add_argument("--into", type=Path, help="write the records into this folder (default: beside each asset)")
    args = ap.parse_args(argv)
    if args.into is not None:
        args.into.mkdir(parents=True, exist_ok=True)
    for name in [args.name] if args.name else sorted(RECIPES):
        for p in record(name, args.out, args.into):
            print(p.relative_to(ROOT) if p.resolve().is_relative_to(ROOT) else p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
