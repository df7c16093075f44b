"""Small helpers for the sentences windcam writes (reports, summaries, messages)."""

from __future__ import annotations

__all__ = ["plural"]


def plural(n: int, noun: str, nouns: str | None = None) -> str:
    """``"1 segment"``, ``"3 segments"``.

    Parameters
    ----------
    n : int
        The count.
    noun : str
        The singular.
    nouns : str, optional
        The plural. Default ``noun + "s"``.

    Returns
    -------
    str

    Examples
    --------
    >>> plural(1, "segment"), plural(0, "segment"), plural(2, "tree reading")
    ('1 segment', '0 segments', '2 tree readings')
    """
    return f"{n} {noun if n == 1 else (nouns or noun + 's')}"
