"""Evaluation (SPEC §4): metrics with day-block bootstrap intervals, figures, HTML report."""

from windcam.evaluate.metrics import (
    REGIMES_KMH,
    Interval,
    block_groups,
    bootstrap,
    classification_report,
    regression_report,
)

__all__ = ["REGIMES_KMH", "Interval", "block_groups", "bootstrap", "classification_report", "evaluate",
           "regression_report"]


def evaluate(*args, **kwargs):  # lazy: keeps torch out of `import windcam.evaluate`
    from windcam.evaluate.run import evaluate as _evaluate

    return _evaluate(*args, **kwargs)
