"""Dataset build: raw videos + station records -> labelled, filtered, split clip dataset."""

from windcam.dataset.build import BuildSummary, build_dataset, data_file_digests
from windcam.dataset.config import DatasetConfig

__all__ = ["BuildSummary", "DatasetConfig", "build_dataset", "data_file_digests"]
