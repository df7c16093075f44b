"""Merge simulator YOLO exports into the shipped detector's training set, adding close-ups.

The simulator films whole trees from a distance; real footage is often a close-up in which
one crown fills the frame and runs off its edges (``tree_window.mp4``). So besides the
exports' own frames, a share of the training frames also yields one close-up each: a
window around one crown, 0.4–1.1× its height (so the crown often runs off the edges),
resized to 640×480, half of them washed by haze (the crown's box clipped to the window;
boxes less than 40 % inside are dropped).

With ``--capture P`` (off in the shipped recipe), every training frame (the exports' and the
close-ups) also goes through what real cameras do to a frame with probability P
(:func:`_capture`, 2026-12-22, issue #29): low resolution (160–480 px wide and back), JPEG
blocking (quality 8–40), sensor noise, a colour cast, a grey storm light, dusk, haze,
motion blur (a hand-held camera), a semi-transparent watermark; the boxes stay and the
validation frames stay clean. Tried once at P 0.5 (12 epochs, without campaign D): weaker
on every held-out campaign and on the real trees, not shipped (docs/models.md).

    python benchmarks/detector/prepare.py OUT/data EXPORT[:SHARE] ... [--capture P]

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


def _capture(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One real camera's damage to a frame, each kind drawn on its own (boxes unchanged)."""
    h, w = img.shape[:2]
    out = img.astype(np.float32)
    if rng.random() < 0.3:  # a grey storm light: desaturated and darker
        grey = out.mean(axis=2, keepdims=True)
        out = (out + rng.uniform(0.3, 0.8) * (grey - out)) * rng.uniform(0.6, 0.95)
    if rng.random() < 0.4:  # white balance off: a colour cast
        out = out * rng.uniform(0.8, 1.2, 3)
    if rng.random() < 0.2:  # dusk
        out = 255 * (np.clip(out, 0, 255) / 255) ** rng.uniform(1.3, 2.0)
    if rng.random() < 0.2:  # haze or rain: washed towards a light grey
        out = out + rng.uniform(0.1, 0.4) * (rng.uniform(180, 235) - out)
    if rng.random() < 0.2:  # a hand-held camera's motion blur
        k = int(rng.integers(3, 10))
        kernel = np.zeros((k, k), np.float32)
        kernel[k // 2] = 1.0 / k
        rot = cv2.getRotationMatrix2D(((k - 1) / 2, (k - 1) / 2), rng.uniform(0, 180), 1.0)
        kernel = cv2.warpAffine(kernel, rot, (k, k))
        out = cv2.filter2D(out, -1, kernel / max(kernel.sum(), 1e-6))
    if rng.random() < 0.4:  # sensor noise
        out = out + rng.normal(0, rng.uniform(2, 8), out.shape)
    if rng.random() < 0.25:  # a semi-transparent watermark or logo in a corner
        mark = np.zeros(out.shape, np.uint8)
        x, y = int(rng.uniform(0.02, 0.6) * w), int(rng.choice([0.08, 0.95]) * h)
        if rng.random() < 0.5:
            cv2.putText(mark, "CAM 01  2024-06-01 12:00", (x, y), cv2.FONT_HERSHEY_SIMPLEX, w / 900, (255, 255, 255),
                        max(1, w // 400), cv2.LINE_AA)
        else:
            cv2.rectangle(mark, (x, max(0, y - h // 12)), (min(w - 1, x + w // 6), y), (255, 255, 255), -1)
        a = rng.uniform(0.2, 0.5)
        out = np.where(mark > 0, (1 - a) * out + a * mark, out)
    img = np.clip(out, 0, 255).astype(np.uint8)
    if rng.random() < 0.5:  # low resolution, back to the size
        tw = int(rng.uniform(160, 480))
        small = cv2.resize(img, (tw, max(16, round(h * tw / w))), interpolation=cv2.INTER_AREA)
        img = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    if rng.random() < 0.5:  # heavy compression: JPEG blocking
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(8, 41))])
        img = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return img


def _copy_with_capture(src: Path, labels: Path, out_img: Path, out_lab: Path, rng: np.random.Generator,
                       share: float) -> None:
    out_img.parent.mkdir(parents=True, exist_ok=True)
    out_lab.parent.mkdir(parents=True, exist_ok=True)
    img = cv2.imread(str(src))
    if rng.random() < share:
        img = _capture(img, rng)
    cv2.imwrite(str(out_img), img, [cv2.IMWRITE_JPEG_QUALITY, 92])
    out_lab.write_bytes(labels.read_bytes() if labels.is_file() else b"")


def main(out: Path, exports: list[Path], shares: list[float], seed: int = 0, capture_share: float = 0.0) -> None:
    rng = np.random.default_rng(seed)
    (out / "images" / "closeup").mkdir(parents=True, exist_ok=True)
    (out / "labels" / "closeup").mkdir(parents=True, exist_ok=True)
    n = 0
    for exp, share in zip(exports, shares, strict=True):
        for p in sorted((exp / "images" / "train").glob("*.jpg")):
            label = exp / "labels" / "train" / f"{p.stem}.txt"
            if capture_share > 0:  # the export's frames are copied, some damaged (the shipped recipe: not)
                _copy_with_capture(p, label, out / "images" / exp.name / p.name,
                                   out / "labels" / exp.name / label.name, rng, capture_share)
            if rng.random() >= share:
                continue
            img = cv2.imread(str(p))
            boxes = read_labels(label, img.shape[1], img.shape[0])
            if not len(boxes):
                continue
            crop, cboxes = _closeup(img, boxes, rng)
            if capture_share > 0 and rng.random() < capture_share:
                crop = _capture(crop, rng)
            stem = f"{exp.name}_{p.stem}"
            cv2.imwrite(str(out / "images" / "closeup" / f"{stem}.jpg"), crop, [cv2.IMWRITE_JPEG_QUALITY, 90])
            write_labels(out / "labels" / "closeup" / f"{stem}.txt", cboxes, 640, 480)
            n += 1
    own = [out / "images" / e.name if capture_share > 0 else e / "images" / "train" for e in exports]
    train = [str(t.resolve()) for t in own] + [str((out / "images" / "closeup").resolve())]
    val = [str((e / "images" / "val").resolve()) for e in exports]
    yaml = "train:\n" + "".join(f"  - {t}\n" for t in train) + "val:\n" + "".join(f"  - {v}\n" for v in val)
    (out / "data.yaml").write_text(yaml + "names:\n  0: tree\n")
    print(f"{n} close-ups; dataset {out / 'data.yaml'}")


if __name__ == "__main__":
    args = sys.argv[2:]
    capture = 0.0
    if "--capture" in args:
        k = args.index("--capture")
        capture = float(args[k + 1])
        args = args[:k] + args[k + 2:]
    specs = [a.split(":") for a in args]
    main(Path(sys.argv[1]), [Path(s[0]) for s in specs], [float(s[1]) if len(s) > 1 else 1.0 for s in specs],
         capture_share=capture)
