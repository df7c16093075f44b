"""Merge simulator YOLO exports into the shipped detector's training set, adding close-ups.

The simulator films whole trees from a distance; real footage is often a close-up in which
one crown fills the frame and runs off its edges (``tree_window.mp4``). So besides the
exports' own frames, a share of the training frames also yields one close-up each: a
window around one crown, 0.4–1.1× its height (so the crown often runs off the edges),
resized to 640×480, half of them washed by haze (the crown's box clipped to the window;
boxes less than 40 % inside are dropped).

    python benchmarks/detector/prepare.py OUT/data EXPORT[:SHARE] ...

``SHARE`` (default 1) is the share of the export's training frames that yield a close-up.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

from windcam.detect.dataset import read_labels, write_labels


def _closeup(img: np.ndarray, boxes: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    h, w = img.shape[:2]
    x1, y1, x2, y2 = boxes[rng.integers(len(boxes))]
    side_h = (y2 - y1) * rng.uniform(0.4, 1.1)
    side_w = side_h * 4 / 3
    cx = (x1 + x2) / 2 + rng.uniform(-0.25, 0.25) * side_w
    cy = (y1 + y2) / 2 + rng.uniform(-0.2, 0.2) * side_h
    wx1, wy1 = cx - side_w / 2, cy - side_h / 2
    scale = 640 / side_w
    m = np.array([[scale, 0, -wx1 * scale], [0, scale, -wy1 * scale]], np.float32)
    out = cv2.warpAffine(img, m, (640, 480), flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
    out = _haze(out, rng)
    b = (boxes - [wx1, wy1, wx1, wy1]) * scale
    clipped = np.clip(b, 0, [640, 480, 640, 480])
    inside = np.prod(clipped[:, 2:] - clipped[:, :2], axis=1) / np.prod(b[:, 2:] - b[:, :2], axis=1)
    return out, clipped[inside >= 0.4]


def _haze(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Half the close-ups seen through haze or a window: washed towards white (0–40 %),
    gamma 0.7–1.3 (real close-ups against a bright sky are often like that)."""
    if rng.random() < 0.5:
        return img
    a, gamma = rng.uniform(0.0, 0.4), rng.uniform(0.7, 1.3)
    f = (img.astype(np.float32) / 255) ** gamma
    return np.clip((f * (1 - a) + a) * 255, 0, 255).astype(np.uint8)


def main(out: Path, exports: list[Path], shares: list[float], seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    (out / "images" / "closeup").mkdir(parents=True, exist_ok=True)
    (out / "labels" / "closeup").mkdir(parents=True, exist_ok=True)
    n = 0
    for exp, share in zip(exports, shares, strict=True):
        for p in sorted((exp / "images" / "train").glob("*.jpg")):
            if rng.random() >= share:
                continue
            img = cv2.imread(str(p))
            boxes = read_labels(exp / "labels" / "train" / f"{p.stem}.txt", img.shape[1], img.shape[0])
            if not len(boxes):
                continue
            crop, cboxes = _closeup(img, boxes, rng)
            stem = f"{exp.name}_{p.stem}"
            cv2.imwrite(str(out / "images" / "closeup" / f"{stem}.jpg"), crop, [cv2.IMWRITE_JPEG_QUALITY, 90])
            write_labels(out / "labels" / "closeup" / f"{stem}.txt", cboxes, 640, 480)
            n += 1
    train = [str((e / "images" / "train").resolve()) for e in exports] + [str((out / "images" / "closeup").resolve())]
    val = [str((e / "images" / "val").resolve()) for e in exports]
    yaml = "train:\n" + "".join(f"  - {t}\n" for t in train) + "val:\n" + "".join(f"  - {v}\n" for v in val)
    (out / "data.yaml").write_text(yaml + "names:\n  0: tree\n")
    print(f"{n} close-ups; dataset {out / 'data.yaml'}")


if __name__ == "__main__":
    specs = [a.split(":") for a in sys.argv[2:]]
    main(Path(sys.argv[1]), [Path(s[0]) for s in specs], [float(s[1]) if len(s) > 1 else 1.0 for s in specs])
