"""YOLO-format detection datasets: read a ``data.yaml`` split as (image, boxes) pairs."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from windcam.errors import DetectorError

__all__ = ["IMAGE_SUFFIXES", "LabelledImage", "label_path", "normalized_to_xyxy", "read_labels", "read_normalized",
           "read_split", "write_labels"]

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".webp")


@dataclass(frozen=True)
class LabelledImage:
    """One annotated frame: its file and its true boxes as YOLO stores them, (m, 4)
    ``cx, cy, w, h`` normalised to the image size."""

    image: Path
    normalized: np.ndarray

    def boxes(self, width: int, height: int) -> np.ndarray:
        """The true boxes in pixels of a ``width`` × ``height`` image.

        Parameters
        ----------
        width, height : int
            The decoded image's size, px.

        Returns
        -------
        ndarray, shape (m, 4), float64
            Boxes ``x1, y1, x2, y2``, px.
        """
        return normalized_to_xyxy(self.normalized, width, height)

    @property
    def xyxy(self) -> np.ndarray:
        """The true boxes in pixels (decodes the image for its size; :meth:`boxes` when it is
        already decoded)."""
        import cv2

        img = cv2.imread(str(self.image))
        if img is None:
            raise DetectorError(f"image {self.image} cannot be decoded")
        return self.boxes(img.shape[1], img.shape[0])


def normalized_to_xyxy(normalized: np.ndarray, width: int, height: int) -> np.ndarray:
    """YOLO's normalised ``cx, cy, w, h`` → boxes ``x1, y1, x2, y2`` in pixels.

    Parameters
    ----------
    normalized : ndarray, shape (m, 4)
        Box centres and sizes as shares of the image width and height.
    width, height : int
        The image's size, px.

    Returns
    -------
    ndarray, shape (m, 4), float64
        Boxes ``x1, y1, x2, y2``, px.
    """
    cx, cy, w, h = np.asarray(normalized, np.float64).reshape(-1, 4).T
    return np.stack([(cx - w / 2) * width, (cy - h / 2) * height, (cx + w / 2) * width, (cy + h / 2) * height],
                    axis=1).reshape(-1, 4)


def label_path(image: Path) -> Path:
    """The label file Ultralytics pairs with ``image``: ``…/images/…/x.jpg`` → ``…/labels/…/x.txt``.

    The last ``images`` folder of the path becomes ``labels``; without one, the ``.txt``
    lies beside the image.

    Parameters
    ----------
    image : Path
        An image file of a dataset.

    Returns
    -------
    Path
        Its label file (not checked to exist).
    """
    parts = list(image.parts)
    for i in range(len(parts) - 1, -1, -1):
        if parts[i] == "images":
            parts[i] = "labels"
            break
    return Path(*parts).with_suffix(".txt")


def read_normalized(path: Path) -> np.ndarray:
    """YOLO label lines ``class cx cy w h`` → normalised ``cx, cy, w, h`` (none if no file).

    The class column is not read: every box counts as a tree.

    Parameters
    ----------
    path : Path
        A YOLO label file; a missing file means an image without boxes.

    Returns
    -------
    ndarray, shape (m, 4), float64
        Box centres and sizes as shares of the image size, in [0, 1]; (0, 4) when there is
        no file or no line.

    Raises
    ------
    DetectorError
        A line is not five numbers with coordinates in [0, 1] (the message names the line).
    """
    if not path.is_file():
        return np.zeros((0, 4))
    rows = []
    for k, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        fields = line.split()
        try:
            values = [float(v) for v in fields]
        except ValueError:
            values = []
        if len(values) != 5 or not all(0 <= v <= 1 for v in values[1:]):
            raise DetectorError(f"{path}:{k}: expected 'class cx cy w h' with coordinates in [0, 1], got {line!r}")
        rows.append(values[1:])
    return np.array(rows, np.float64).reshape(-1, 4)


def read_labels(path: Path, width: int, height: int) -> np.ndarray:
    """YOLO label lines → boxes in pixels of a ``width`` × ``height`` image.

    Parameters
    ----------
    path : Path
        A YOLO label file (:func:`read_normalized`).
    width, height : int
        The image's size, px.

    Returns
    -------
    ndarray, shape (m, 4), float64
        Boxes ``x1, y1, x2, y2``, px; (0, 4) when there is no file.
    """
    return normalized_to_xyxy(read_normalized(path), width, height)


def write_labels(path: Path, xyxy: np.ndarray, width: int, height: int) -> None:
    """Boxes in pixels → a YOLO label file (class 0).

    Parameters
    ----------
    path : Path
        The label file to write (replaced; not atomically).
    xyxy : ndarray, shape (m, 4)
        Boxes ``x1, y1, x2, y2``, px.
    width, height : int
        The image's size, px: coordinates are written as shares of it, six decimals.
    """
    lines = [f"0 {(a + c) / 2 / width:.6f} {(b + d) / 2 / height:.6f} {(c - a) / width:.6f} {(d - b) / height:.6f}"
             for a, b, c, d in np.asarray(xyxy, np.float64).reshape(-1, 4)]
    path.write_text("\n".join(lines) + ("\n" if lines else ""))


def _split_dirs(data_yaml: Path, split: str) -> list[Path]:
    try:
        data = yaml.safe_load(data_yaml.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise DetectorError(f"detector dataset {data_yaml} cannot be read: {exc}") from None
    if not isinstance(data, dict) or split not in data:
        have = sorted(k for k in (data or {}) if k in ("train", "val", "test"))
        raise DetectorError(f"detector dataset {data_yaml} has no '{split}' split (it has: {', '.join(have)})")
    root = data_yaml.parent
    if data.get("path"):  # a relative path is relative to the data.yaml's folder
        root = Path(data["path"]) if Path(data["path"]).is_absolute() else data_yaml.parent / data["path"]
    entries = data[split] if isinstance(data[split], list) else [data[split]]
    return [p if p.is_absolute() else root / p for p in map(Path, entries)]


def read_split(data_yaml: str | Path, split: str = "val") -> list[LabelledImage]:
    """Every image of one split of an Ultralytics dataset, with its true boxes.

    Only the label files are read here; images are decoded by whoever needs their pixels.

    Parameters
    ----------
    data_yaml : str or Path
        An Ultralytics dataset file; its ``path`` (relative to its own folder) and the
        split's folder or folders locate the images.
    split : str, optional
        The split: ``"train"``, ``"val"`` (default) or ``"test"``.

    Returns
    -------
    list of LabelledImage
        Every image (suffix in :data:`IMAGE_SUFFIXES`) under the split's folders, searched
        recursively and sorted per folder; an image without a label file has no boxes.

    Raises
    ------
    DetectorError
        The file is missing or unreadable, has no such split, a split folder is missing, a
        label file is malformed, or the split holds no images.
    """
    data_yaml = Path(data_yaml)
    if not data_yaml.is_file():
        raise DetectorError(f"detector dataset {data_yaml} does not exist")
    out = []
    for folder in _split_dirs(data_yaml, split):
        if not folder.is_dir():
            raise DetectorError(f"{data_yaml}: {split} folder {folder} does not exist")
        for image in sorted(p for p in folder.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES):
            out.append(LabelledImage(image, read_normalized(label_path(image))))
    if not out:
        raise DetectorError(f"{data_yaml}: the {split} split holds no images")
    return out
