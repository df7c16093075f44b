"""Every shipped model file has a provenance record whose digest is the file's own."""

import hashlib
import json
from pathlib import Path

import windcam

ASSETS = Path(windcam.__file__).resolve().parent / "assets"
MODELS = sorted(p for p in ASSETS.rglob("*") if p.is_file() and not p.name.endswith(".json"))


def test_every_shipped_file_has_a_provenance_that_matches_it():
    assert len(MODELS) >= 8  # the detector (.pt, .onnx) and three motion models (.safetensors, .onnx)
    for path in MODELS:
        record = path.with_name(path.name + ".provenance.json")
        assert record.is_file(), f"{path.name} has no provenance record"
        doc = json.loads(record.read_text())
        assert doc["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest(), f"{path.name} changed since recorded"
        assert doc["bytes"] == path.stat().st_size and doc["file"] == path.relative_to(ASSETS).as_posix()
        assert len(doc["git_commit"]) == 40 and doc["command"].startswith("bash benchmarks/rebuild.sh ")
        assert doc["recipe"] and len(doc["training_data"]["sha256"]) == 64

