"""The seed's CNNs (SPEC §3): the Phase-1 network of Table 4.3 and the motion-CNN of §4.3.4.

Both share one trunk, written exactly as Table 4.3 lists it:

====================  ==============  ======  ====
layer                 output (224 in) kernel  #F
====================  ==============  ======  ====
Conv 1 + ReLU         112 × 112 × 32  7×7/2   32
MaxPool               56 × 56 × 32    3×3/2   –
Conv 2 + ReLU         56 × 56 × 64    3×3/1   64
Conv 3 + ReLU         28 × 28 × 128   3×3/2   128
Conv 4 + ReLU         14 × 14 × 256   3×3/2   256
GlobalAvgPool         256             –       –
====================  ==============  ======  ====

The Phase-1 head is Dense 128 + ReLU → Dropout 0.5 → 8 logits (classification) or 1 value
(regression, km/h); the motion-CNN maps the pooled 256-vector straight to one value
(km/h). Padding keeps the sizes of the table ("same" padding: 3 for 7×7, 1 for 3×3).
"""

from __future__ import annotations

from typing import Literal

import torch
from torch import nn

__all__ = ["MotionCNN", "Phase1CNN", "Trunk"]

Task = Literal["classification", "regression"]


class Trunk(nn.Module):
    """Conv 1–4 of Table 4.3 and global average pooling: (N, C, H, W) → (N, 256)."""

    out_features = 256

    def __init__(self, in_channels: int) -> None:
        super().__init__()
        self.layers = nn.Sequential(
            nn.Conv2d(in_channels, 32, 7, stride=2, padding=3), nn.ReLU(inplace=True),
            nn.MaxPool2d(3, stride=2, padding=1),
            nn.Conv2d(32, 64, 3, stride=1, padding=1), nn.ReLU(inplace=True),
            nn.Conv2d(64, 128, 3, stride=2, padding=1), nn.ReLU(inplace=True),
            nn.Conv2d(128, 256, 3, stride=2, padding=1), nn.ReLU(inplace=True),
            nn.AdaptiveAvgPool2d(1), nn.Flatten(),
        )

    @property
    def stem(self) -> nn.Module:
        """Conv 1, the 7×7 stride-2 layer that reads the input frames (and flow)."""
        return self.layers[0]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Conv 1–4 and global average pooling.

        Parameters
        ----------
        x : torch.Tensor, shape (N, C, H, W), float32
            A batch of model inputs (:func:`~windcam.models.inputs.input_tensor`).

        Returns
        -------
        torch.Tensor, shape (N, 256), float32
            Pooled features.
        """
        return self.layers(x)


class Phase1CNN(nn.Module):
    """Single-tree CNN of Table 4.3.

    Parameters
    ----------
    in_channels : int
        Input depth: the clip's sampled frames (:class:`~windcam.clips.spec.ClipSpec`'s ``n_frames``).
    task : {"classification", "regression"}
        8 logits (wind classes of Table 4.1) or 1 value, km/h.
    n_classes : int
        Number of classes when ``task="classification"``.
    """

    def __init__(self, *, in_channels: int, task: Task = "classification", n_classes: int) -> None:
        super().__init__()
        if task not in ("classification", "regression"):
            raise ValueError(f"task must be 'classification' or 'regression', got {task!r}")
        self.in_channels, self.task = in_channels, task
        self.n_outputs = n_classes if task == "classification" else 1
        self.trunk = Trunk(in_channels)
        self.head = nn.Sequential(nn.Linear(Trunk.out_features, 128), nn.ReLU(inplace=True), nn.Dropout(0.5),
                                  nn.Linear(128, self.n_outputs))

    def forward_features(self, x: torch.Tensor) -> torch.Tensor:
        """(N, C, H, W) z-scored clip → (N, 256) pooled features.

        Parameters
        ----------
        x : torch.Tensor, shape (N, C, H, W), float32
            A batch of z-scored clips (:func:`~windcam.models.inputs.input_tensor`), C = ``in_channels``.

        Returns
        -------
        torch.Tensor, shape (N, 256), float32
            The trunk's pooled features.
        """
        return self.trunk(x)

    def forward_head(self, features: torch.Tensor) -> torch.Tensor:
        """(N, 256) → (N, 8) logits or (N,) km/h.

        Parameters
        ----------
        features : torch.Tensor, shape (N, 256), float32
            :meth:`forward_features`' output.

        Returns
        -------
        torch.Tensor, shape (N, n_classes) or (N,), float32
            Class logits (classification) or wind speeds, km/h (regression).
        """
        out = self.head(features)
        return out if self.task == "classification" else out[:, 0]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """A batch of clips → class logits or wind speeds.

        Parameters
        ----------
        x : torch.Tensor, shape (N, C, H, W), float32
            A batch of z-scored clips, C = ``in_channels``.

        Returns
        -------
        torch.Tensor, shape (N, n_classes) or (N,), float32
            Class logits (classification) or wind speeds, km/h (regression).
        """
        return self.forward_head(self.forward_features(x))


class MotionCNN(nn.Module):
    """Per-tree motion-CNN of §4.3.4: the Table 4.3 trunk on 20 grey frames + the flow
    channel, pooled 256-vector → one linear output, km/h."""

    def __init__(self, *, in_channels: int, task: Task = "regression") -> None:
        super().__init__()
        if task != "regression":
            raise ValueError(f"motion-cnn is a regressor (task='regression'), got task={task!r}")
        self.in_channels, self.task, self.n_outputs = in_channels, task, 1
        self.trunk = Trunk(in_channels)
        self.head = nn.Linear(Trunk.out_features, 1)

    def forward_features(self, x: torch.Tensor) -> torch.Tensor:
        """(N, C, H, W) z-scored tensor → (N, 256) pooled features.

        Parameters
        ----------
        x : torch.Tensor, shape (N, C, H, W), float32
            A batch of model inputs (:func:`~windcam.models.inputs.input_tensor`): the z-scored
            frames and, last, the flow channel; C = ``in_channels``.

        Returns
        -------
        torch.Tensor, shape (N, 256), float32
            The trunk's pooled features.
        """
        return self.trunk(x)

    def forward_head(self, features: torch.Tensor) -> torch.Tensor:
        """(N, 256) → (N,) km/h.

        Parameters
        ----------
        features : torch.Tensor, shape (N, 256), float32
            :meth:`forward_features`' output.

        Returns
        -------
        torch.Tensor, shape (N,), float32
            Wind speeds, km/h (unclipped; :func:`~windcam.models.backend.wind_kmh` clips at 0).
        """
        return self.head(features)[:, 0]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """A batch of model inputs → wind speeds.

        Parameters
        ----------
        x : torch.Tensor, shape (N, C, H, W), float32
            A batch of model inputs, C = ``in_channels``.

        Returns
        -------
        torch.Tensor, shape (N,), float32
            Wind speeds, km/h (unclipped).
        """
        return self.forward_head(self.forward_features(x))
