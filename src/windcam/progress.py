"""The one progress-callback type of the library.

Long functions (simulation, dataset build, downloads, later training and estimation) take
an optional ``progress: Progress`` and call it with :class:`ProgressUpdate` values; the CLI
turns them into progress bars (or periodic lines when stdout is not a terminal). The
library never prints.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["Progress", "ProgressUpdate"]


@dataclass(frozen=True)
class ProgressUpdate:
    """One progress report.

    Attributes
    ----------
    task : str
        What is being counted: ``"overall"`` for a whole run, else an item's name (a
        video, a station file).
    done : int
        Units finished so far (frames, files, videos).
    total : int or None
        Units expected; None when unknown.
    info : dict
        Extra figures to show (e.g. clips kept and dropped so far).
    """

    task: str
    done: int
    total: int | None = None
    info: dict[str, object] = field(default_factory=dict)

    @property
    def overall(self) -> bool:
        return self.task == "overall"


Progress = Callable[[ProgressUpdate], None]
