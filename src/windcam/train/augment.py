"""Label-preserving augmentation of training clips (not in the seed's recipe; off by default).

A tree's wind speed does not change when its clip is mirrored left to right (the seed's
detector training flips for the same reason: a crown's orientation is not tied to the wind's
direction) or played backwards (a sway is an oscillation; its speed is the same either
way). Each operation is applied to a random half of a batch's clips, drawn from the
caller's generator, so that a run stays deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal, get_args

if TYPE_CHECKING:
    import torch

__all__ = ["AUGMENTATIONS", "Augmentation", "augment_batch"]

Augmentation = Literal["hflip", "reverse"]
#: What each of :data:`Augmentation` does, for the config's documentation.
AUGMENTATIONS: dict[str, str] = {
    "hflip": "mirror the clip left to right (its flow channel too)",
    "reverse": "play the clip's frames backwards (the flow channel, a mean over the frame pairs, stays)",
}


def augment_batch(x: torch.Tensor, ops: Sequence[str], *, n_frames: int,
                  generator: torch.Generator) -> torch.Tensor:
    """The batch ``x`` (N, C, H, W) with each of ``ops`` applied to a random half of its clips.

    Parameters
    ----------
    x : Tensor, shape (N, C, H, W)
        Model inputs: ``n_frames`` grey frames first, then any other channel (the flow map).
    ops : sequence of {"hflip", "reverse"}
        The augmentations (:data:`AUGMENTATIONS`); empty: ``x`` unchanged.
    n_frames : int
        How many of the leading channels are the clip's frames, in time order.
    generator : torch.Generator
        The draws of which clips each operation touches.

    Returns
    -------
    Tensor, shape (N, C, H, W)
        A new tensor where anything changed, else ``x`` itself.
    """
    import torch

    unknown = sorted(set(ops) - set(get_args(Augmentation)))
    if unknown:
        raise ValueError(f"unknown augmentation {unknown[0]!r}: expected one of {', '.join(get_args(Augmentation))}")
    if not 1 <= n_frames <= x.shape[1]:
        raise ValueError(f"n_frames {n_frames}: the batch has {x.shape[1]} channels")
    for op in ops:
        pick = torch.rand(x.shape[0], generator=generator) < 0.5
        if not pick.any():
            continue
        x, sel = x.clone(), x[pick]
        if op == "hflip":
            sel = torch.flip(sel, dims=(3,))
        else:
            sel[:, :n_frames] = torch.flip(sel[:, :n_frames], dims=(1,))
        x[pick] = sel
    return x
