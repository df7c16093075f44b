"""A built dataset's folder as readers see it: ``clips_metadata.csv`` and one ``.npy`` per
clip under its split (``train/``, ``val/``, ``test/``). The one place that says whether a
folder is a dataset and whether its clips are all there."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from windcam.errors import DatasetError

__all__ = ["METADATA", "read_clips_metadata"]

#: The table of a dataset's clips, written last by ``windcam dataset build``.
METADATA = "clips_metadata.csv"

_NEEDED = ("filename", "split", "wind_kmh")


def read_clips_metadata(root: str | Path, *, split: str | None = None, check_files: bool = False) -> pd.DataFrame:
    """The clips of the dataset at ``root`` (all, or one ``split``'s), as rows of
    ``clips_metadata.csv``.

    Parameters
    ----------
    root : path
        A folder written by ``windcam dataset build``.
    split : {"train", "val", "test"}, optional
        Only this split's clips (index reset).
    check_files : bool
        Also check that every clip's ``.npy`` file is there (one ``stat`` per clip).

    Raises
    ------
    DatasetError
        ``root`` is not a dataset (no readable metadata table with ``filename``, ``split``
        and ``wind_kmh``), or, with ``check_files``, clips it lists are missing.
    """
    root = Path(root)
    path = root / METADATA
    if not path.is_file():
        what = "does not exist" if not root.exists() else "is not a windcam dataset"
        raise DatasetError(f"{root} {what} (no {METADATA}); build one with windcam dataset build")
    try:
        meta = pd.read_csv(path)
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError) as exc:
        raise DatasetError(f"{path}: not a clips table ({exc})") from None
    missing_columns = [c for c in _NEEDED if c not in meta.columns]
    if missing_columns:
        raise DatasetError(f"{path}: no column(s) {', '.join(missing_columns)}; not a table windcam dataset build "
                           "wrote")
    if split is not None:
        meta = meta[meta["split"] == split].reset_index(drop=True)
    if check_files:
        absent = [f"{s}/{f}" for s, f in zip(meta["split"], meta["filename"], strict=True)
                  if not (root / s / f).is_file()]
        if absent:
            raise DatasetError(f"{root}: {len(absent)} of {len(meta)} clips it lists are missing (first: {absent[0]}); "
                               "the dataset is incomplete: build it again (windcam dataset build)")
    return meta
