"""A serial chain from explicit segments, for users' own geometry."""

from __future__ import annotations

from typing import Sequence

from ..anthropometry import Segment
from .tree import Body, PlanarTree


def serial_chain(segments: Sequence[Segment], axis_signs: Sequence[float] | None = None,
                 direction: str = "down", gravity: float = 9.81) -> PlanarTree:
    """Revolute chain: segment i hangs from (or stands on) segment i-1's distal end.

    Parameters
    ----------
    segments : sequence of Segment
        Proximal to distal; each segment's COM lies on its axis at ``com`` [m]
        from its proximal joint.
    axis_signs : sequence of float, optional
        +1 (counter-clockwise positive) or -1 per joint; default all +1.
    direction : {"down", "up"}
        Segment axes along -y (a hanging leg) or +y (an inverted pendulum) at q = 0.
    gravity : float
        [m/s^2]

    Returns
    -------
    PlanarTree
        Coordinates named after the segments; the first joint is pinned to the world origin.
    """
    if direction not in ("down", "up"):
        raise ValueError(f"direction must be 'down' or 'up', got {direction!r}")
    if not segments:
        raise ValueError("serial_chain needs at least one segment")
    axis_signs = [1.0] * len(segments) if axis_signs is None else list(axis_signs)
    if len(axis_signs) != len(segments):
        raise ValueError("one axis sign per segment is needed")
    s = -1.0 if direction == "down" else 1.0
    bodies = []
    for i, seg in enumerate(segments):
        offset = (0.0, s * segments[i - 1].length) if i else (0.0, 0.0)
        bodies.append(Body(seg.name, i - 1, seg.mass, (0.0, s * seg.com), seg.inertia,
                           offset=offset, axis_sign=float(axis_signs[i])))
    return PlanarTree(tuple(bodies), gravity=gravity)
