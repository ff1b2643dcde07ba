"""Text labels on overlay frames that never overlap one another.

Two objects drawn at one place (a cyclist beside a vehicle, a wheelchair user crossing in
front of a car) used to have their class names written on top of each other. A
:class:`LabelPlacer` keeps the rectangles of the labels already drawn on a frame and puts
each new one at the first free place among a few candidates around its anchor (below, above,
then further down), so every label stays readable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

FONT = cv2.FONT_HERSHEY_SIMPLEX


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle in pixels (``x0 <= x < x1``, ``y0 <= y < y1``)."""

    x0: int
    y0: int
    x1: int
    y1: int

    def overlaps(self, other: Rect) -> bool:
        """True when the two rectangles share at least one pixel."""
        return self.x0 < other.x1 and other.x0 < self.x1 and self.y0 < other.y1 and other.y0 < self.y1


@dataclass
class LabelPlacer:
    """Draws labels on one image, each where it overlaps none drawn before.

    Parameters
    ----------
    image : ndarray
        The BGR ``uint8`` image drawn on (in place).
    scale : float
        Font scale of :data:`FONT`.
    thickness : int
        Stroke width of the text.
    placed : list of Rect
        The rectangles taken so far (filled as labels are drawn).
    """

    image: np.ndarray
    scale: float = 0.4
    thickness: int = 1
    placed: list[Rect] = field(default_factory=list)

    def size(self, text: str) -> tuple[int, int]:
        """``(width, height)`` of ``text`` in pixels, the outline and the descent included."""
        (w, h), base = cv2.getTextSize(text, FONT, self.scale, self.thickness + 2)
        return w + 2, h + base + 2

    def place(self, text: str, below: tuple[float, float], above: tuple[float, float]) -> Rect:
        """The rectangle where ``text`` goes: under ``below`` (its top-left anchor) when free, else over
        ``above`` (its bottom-left anchor), else the first free place further down, then further up.

        The rectangle is kept inside the image where the image is large enough; it is recorded as taken.
        """
        w, h = self.size(text)
        height, width = self.image.shape[:2]
        bx, by = round(below[0]), round(below[1])
        ax, ay = round(above[0]), round(above[1])
        candidates = [(bx, by), (ax, ay - h)]
        candidates += [(bx, by + k * h) for k in range(1, 8)] + [(ax, ay - h - k * h) for k in range(1, 8)]
        chosen = None
        for x, y in candidates:
            x = min(max(0, x), max(0, width - w))
            y = min(max(0, y), max(0, height - h))
            rect = Rect(x, y, x + w, y + h)
            if chosen is None:
                chosen = rect  # the first candidate when every place is taken
            if not any(rect.overlaps(p) for p in self.placed):
                chosen = rect
                break
        assert chosen is not None
        self.placed.append(chosen)
        return chosen

    def draw(self, text: str, colour: tuple[int, int, int], below: tuple[float, float],
             above: tuple[float, float] | None = None) -> Rect:
        """Draw ``text`` in ``colour`` (with a dark outline) at the place :meth:`place` chooses."""
        rect = self.place(text, below, below if above is None else above)
        _, base = cv2.getTextSize(text, FONT, self.scale, self.thickness + 2)
        org = (rect.x0 + 1, rect.y1 - base - 1)
        cv2.putText(self.image, text, org, FONT, self.scale, (0, 0, 0), self.thickness + 2, cv2.LINE_AA)
        cv2.putText(self.image, text, org, FONT, self.scale, colour, self.thickness, cv2.LINE_AA)
        return rect
