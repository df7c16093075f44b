"""Import a CVAT export in YOLO format into an Ultralytics dataset (one class, ``tree``).

CVAT's "YOLO 1.1" export holds ``obj.names``, ``obj.data``, ``train.txt`` and
``obj_train_data/*.txt`` (with the images when "save images" was ticked); its "Ultralytics
YOLO Detection" export holds ``data.yaml``, ``images/`` and ``labels/``. Either works, as
a zip or an unpacked folder; images missing from the export are looked up by name in
``images_dir`` (the folder ``windcam detector frames`` wrote).

The split is 85/15 train/val by *recording day and source video*, read from the frame
names of ``windcam detector frames`` (``20240315T110138.250Z_cam1.jpg``) or their JSON
sidecars, so near-duplicate frames of one video and day never straddle it.
"""

from __future__ import annotations

import re
import shutil
import tempfile
import zipfile
from pathlib import Path

import yaml

from windcam.clips.splits import split_days
from windcam.detect.dataset import IMAGE_SUFFIXES
from windcam.errors import DetectorError
from windcam.io import write_text_atomic

__all__ = ["import_cvat", "source_key"]

_NAME = re.compile(r"^(?P<day>\d{8})T\d{6}(?:\.\d+)?Z_(?P<video>.+)$")
_NOT_LABELS = {"train.txt", "valid.txt", "val.txt", "test.txt", "obj.names", "obj.data"}


def source_key(image: Path) -> str:
    """``YYYY-MM-DD|video`` for a frame: the key :func:`import_cvat` splits by.

    Read from the frame's name (``20240315T110138.250Z_cam1``, as
    :func:`~windcam.detect.video.frame_name` writes it) or else its JSON sidecar
    (``time_utc``, ``video``); the image's own name when neither says.

    Parameters
    ----------
    image : Path
        The frame's image file.

    Returns
    -------
    str
        ``YYYY-MM-DD|video``; ``9999-99-99|<image stem>`` (sorted last) when neither the name
        nor a sidecar gives the day and video.
    """
    m = _NAME.match(image.stem)
    if m:
        d = m["day"]
        return f"{d[:4]}-{d[4:6]}-{d[6:]}|{m['video']}"
    sidecar = image.with_suffix(".json")
    if sidecar.is_file():
        import json

        try:
            meta = json.loads(sidecar.read_text())
            return f"{str(meta['time_utc'])[:10]}|{Path(meta['video']).stem}"
        except (ValueError, KeyError, TypeError):
            pass
    return f"9999-99-99|{image.stem}"


def _class_names(root: Path) -> list[str]:
    for names in root.rglob("obj.names"):
        return [n.strip() for n in names.read_text().splitlines() if n.strip()]
    for data in root.rglob("data.yaml"):
        content = yaml.safe_load(data.read_text()) or {}
        names = content.get("names", {})
        return list(names.values()) if isinstance(names, dict) else list(names)
    return ["tree"]


def _tree_class(names: list[str], source: Path) -> int:
    if len(names) == 1:
        return 0
    lowered = [n.lower() for n in names]
    if "tree" not in lowered:
        raise DetectorError(f"{source}: the export has classes {names} and none is 'tree'")
    return lowered.index("tree")


def _extract(source: Path, into: Path) -> Path:
    if source.is_dir():
        return source
    if not zipfile.is_zipfile(source):
        raise DetectorError(f"annotations {source}: expected a CVAT YOLO export (.zip or folder)")
    with zipfile.ZipFile(source) as zf:
        for member in zf.namelist():
            target = (into / member).resolve()
            if not target.is_relative_to(into.resolve()):
                raise DetectorError(f"{source}: member {member!r} would unpack outside the folder; refused")
        zf.extractall(into)
    return into


def _labelled_images(root: Path, images_dir: Path | None) -> list[tuple[Path, Path]]:
    images = {p.stem: p for p in root.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES}
    if images_dir is not None:
        for p in images_dir.rglob("*"):
            if p.suffix.lower() in IMAGE_SUFFIXES:
                images.setdefault(p.stem, p)
    pairs, missing = [], []
    for label in sorted(root.rglob("*.txt")):
        if label.name in _NOT_LABELS:
            continue
        if label.stem in images:
            pairs.append((images[label.stem], label))
        else:
            missing.append(label.stem)
    if missing:
        where = f" or in {images_dir}" if images_dir else "; give the folder of the frames (images_dir)"
        raise DetectorError(f"{len(missing)} labelled frames have no image in the export{where}, "
                            f"e.g. {missing[0]!r}", settings=("images_dir",))
    if not pairs:
        raise DetectorError(f"{root}: no YOLO label files found (expected obj_train_data/*.txt or labels/*.txt)")
    return pairs


def _convert(label: Path, tree: int) -> str:
    out = []
    for k, line in enumerate(label.read_text().splitlines(), 1):
        fields = line.split()
        if not fields:
            continue
        try:
            cls, coords = int(fields[0]), [float(v) for v in fields[1:]]
        except ValueError:
            cls, coords = -1, []
        if len(coords) != 4 or not all(0 <= v <= 1 for v in coords):
            raise DetectorError(f"{label}:{k}: expected 'class cx cy w h' normalised to [0, 1], got {line!r}")
        if cls == tree:
            out.append("0 " + " ".join(f"{v:.6f}" for v in coords))
    return "\n".join(out) + ("\n" if out else "")


def import_cvat(annotations: str | Path, out: str | Path, *, images_dir: str | Path | None = None,
                split: tuple[float, float] = (85, 15)) -> Path:
    """Convert a CVAT YOLO export into an Ultralytics dataset in ``out``; return its ``data.yaml``.

    Only the ``tree`` class is kept, as class 0 (an export with a single class is taken to be
    trees). Frames are split chronologically by :func:`source_key` (recording day and video)
    with :func:`~windcam.clips.splits.split_days`; where too few days and videos leave no
    validation split, ``val`` points at the training images.

    Parameters
    ----------
    annotations : str or Path
        The export ("YOLO 1.1" or "Ultralytics YOLO Detection"), as a ``.zip`` or a folder.
    out : str or Path
        Output folder, new or empty: ``images/<split>/``, ``labels/<split>/`` and ``data.yaml``.
    images_dir : str or Path, optional
        Where to look up, by file stem, the images the export lacks (e.g. the folder
        ``windcam detector frames`` wrote).
    split : (float, float), optional
        Train and validation shares of the day-and-video keys (counts when they add up to
        the number of keys). Default 85/15.

    Returns
    -------
    Path
        ``out/data.yaml``.

    Raises
    ------
    DetectorError
        The export is missing, not a zip or folder, unsafe to unpack, has no ``tree`` class,
        no label files, a malformed label line or a labelled frame without an image; or
        ``out`` is not empty.
    """
    annotations, out = Path(annotations), Path(out)
    if not annotations.exists():
        raise DetectorError(f"annotations {annotations} do not exist")
    if out.exists() and any(out.iterdir()):
        raise DetectorError(f"output folder {out} is not empty")
    with tempfile.TemporaryDirectory() as tmp:
        root = _extract(annotations, Path(tmp))
        tree = _tree_class(_class_names(root), annotations)
        pairs = _labelled_images(root, Path(images_dir) if images_dir else None)
        keys = {img: source_key(img) for img, _ in pairs}
        assignment = split_days(keys.values(), (split[0], split[1], 0))
        for img, label in pairs:
            part = assignment[keys[img]]
            (out / "images" / part).mkdir(parents=True, exist_ok=True)
            (out / "labels" / part).mkdir(parents=True, exist_ok=True)
            shutil.copyfile(img, out / "images" / part / img.name)
            write_text_atomic(out / "labels" / part / f"{img.stem}.txt", _convert(label, tree))
    parts = sorted({assignment[k] for k in keys.values()})
    lines = [f"{p}: images/{p}" for p in parts]
    if "val" not in parts:
        lines.append("val: images/train  # too few videos/days for a separate validation split")
    return write_text_atomic(out / "data.yaml", "\n".join(lines) + "\nnames:\n  0: tree\n")
