"""The classifier's loss: the seed's cross-entropy, optionally class-balanced and on ordinal
soft targets (``TrainConfig.class_weights``, ``TrainConfig.ordinal_sigma_bins``).

The seed trained its eight-bin classifier on one-hot targets with no class rebalancing
(§5.1). Both options are departures, for small campaigns: balanced weights give each bin
the same say in the loss (what macro F1 scores), and soft targets give a neighbouring bin
part of the credit, since the bins are ordered wind speeds.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["balanced_class_weights", "classification_loss", "ordinal_targets"]


def balanced_class_weights(class_ids: np.ndarray, n_classes: int) -> np.ndarray:
    """Per-class weights ``n / (k · n_c)`` over the classes present (sklearn's "balanced").

    Parameters
    ----------
    class_ids : ndarray, shape (n,), int
        The training clips' class ids, in ``[0, n_classes)``.
    n_classes : int
        Number of classes (bins).

    Returns
    -------
    ndarray, shape (n_classes,), float32
        The weight of each class; a class with no training clip gets 0 (it never appears as
        a target).
    """
    from sklearn.utils.class_weight import compute_class_weight

    ids = np.asarray(class_ids, dtype=np.int64)
    present = np.unique(ids)
    weights = np.zeros(n_classes, dtype=np.float32)
    weights[present] = compute_class_weight("balanced", classes=present, y=ids)
    return weights


def ordinal_targets(class_ids: np.ndarray, n_classes: int, sigma_bins: float) -> np.ndarray:
    """Soft targets: a Gaussian over the bin indices centred on each true bin, summing to 1.

    Parameters
    ----------
    class_ids : ndarray, shape (n,), int
        True class ids.
    n_classes : int
        Number of classes (bins).
    sigma_bins : float
        Standard deviation of the Gaussian, in bins (> 0).

    Returns
    -------
    ndarray, shape (n, n_classes), float32
        Each row a probability distribution, largest at the true bin.
    """
    d = np.arange(n_classes)[None, :] - np.asarray(class_ids, dtype=np.float64)[:, None]
    p = np.exp(-0.5 * (d / sigma_bins) ** 2)
    return (p / p.sum(axis=1, keepdims=True)).astype(np.float32)


def classification_loss(*, n_classes: int, class_weights: np.ndarray | None = None,
                        sigma_bins: float | None = None) -> Any:
    """The loss of a classifier run: ``loss(logits (n, k), class ids (n,)) → scalar``.

    Without weights and soft targets it is ``torch.nn.CrossEntropyLoss()``, the seed's.
    Otherwise each clip's cross-entropy against its (soft) target is weighted by its true
    class's weight and the sum divided by the sum of those weights, as torch weighs hard
    targets.

    Parameters
    ----------
    n_classes : int
        Number of classes (bins).
    class_weights : ndarray, shape (n_classes,), optional
        Per-class weights (:func:`balanced_class_weights`); default all 1.
    sigma_bins : float, optional
        σ of the ordinal soft targets, bins (:func:`ordinal_targets`); default one-hot.

    Returns
    -------
    torch.nn.Module
        Called as ``loss(logits, class_ids)``.
    """
    import torch

    if class_weights is None and sigma_bins is None:
        return torch.nn.CrossEntropyLoss()
    weights = torch.ones(n_classes) if class_weights is None else torch.as_tensor(class_weights, dtype=torch.float32)
    table = torch.eye(n_classes) if sigma_bins is None else torch.from_numpy(
        ordinal_targets(np.arange(n_classes), n_classes, sigma_bins))

    class _Loss(torch.nn.Module):
        def forward(self, logits: torch.Tensor, class_ids: torch.Tensor) -> torch.Tensor:
            ids = class_ids.long()
            per_clip = -(table[ids] * torch.log_softmax(logits, dim=1)).sum(dim=1)
            w = weights[ids]
            return (w * per_clip).sum() / w.sum().clamp_min(1e-12)

    return _Loss()
