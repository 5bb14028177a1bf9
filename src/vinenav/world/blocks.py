"""Vine blocks in row coordinates: ours and its neighbours (world file ``neighbours:``).

Every block lives in the world's :class:`~vinenav.world.frame.RowFrame` — ``s`` along
row 1's centre line, ``v`` to its left — and is the box between its row-start and
row-end radial lines and its two outermost walls::

            v ↑        left neighbour (gap_m beyond our outermost left wall)
              │   ┌──────────────────────┐
              │   └──────────────────────┘
     start    │   ┌──────────────────────┐      end neighbour
    neighbour │   │       our block      │   (gap_m beyond s = L; aligned:
              │   │  s ∈ [0, L]          │    its walls at our walls' v)
              │   └──────────────────────┘
              └──────────────────────────────→ s

On curved rows the boxes are annular sectors (constant ``s`` is a radial line);
gaps and lengths are measured along row 1 (``v = 0``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vinenav.core.geometry import FloatArray
from vinenav.world.config import NeighbourConfig, VineyardConfig


@dataclass(frozen=True, slots=True)
class Block:
    """One vine block: its extent in row coordinates and the lateral offsets of its walls.

    ``index`` 0 is the block the mission covers; neighbours follow in file order.
    """

    index: int
    s_min_m: float
    s_max_m: float
    wall_v_m: FloatArray

    @property
    def v_min_m(self) -> float:
        """Lateral offset (m) of the block's right-most wall."""
        return float(self.wall_v_m[0])

    @property
    def v_max_m(self) -> float:
        """Lateral offset (m) of the block's left-most wall."""
        return float(self.wall_v_m[-1])

    @property
    def length_m(self) -> float:
        """Row length (m, along row 1's parameter ``s``)."""
        return self.s_max_m - self.s_min_m

    def contains(self, s_m: FloatArray, v_m: FloatArray) -> np.ndarray:
        """True for row coordinates inside the block (between its ends and outer walls)."""
        s = np.asarray(s_m)
        v = np.asarray(v_m)
        return np.asarray(
            (s >= self.s_min_m) & (s <= self.s_max_m) & (v >= self.v_min_m) & (v <= self.v_max_m)
        )


def neighbour_block(
    index: int, neighbour: NeighbourConfig, ours: Block, vineyard: VineyardConfig
) -> Block:
    """Where ``neighbour`` lies with respect to our block ``ours`` (see the module doc)."""
    spacing = vineyard.row_spacing_m
    rows = neighbour.rows if neighbour.rows is not None else vineyard.rows
    length = neighbour.row_length_m if neighbour.row_length_m is not None else ours.length_m
    j = np.arange(rows + 1, dtype=np.float64)
    if neighbour.side in ("end", "start"):
        shift = 0.0 if neighbour.aligned else 0.5 * spacing
        walls = (j - 0.5) * spacing + shift
        if neighbour.side == "end":
            s_min = ours.s_max_m + neighbour.gap_m
        else:
            s_min = ours.s_min_m - neighbour.gap_m - length
        return Block(index, s_min, s_min + length, walls)
    s_min = ours.s_min_m + (0.0 if neighbour.aligned else 0.25 * length)
    if neighbour.side == "left":
        walls = ours.v_max_m + neighbour.gap_m + j * spacing
    else:
        walls = ours.v_min_m - neighbour.gap_m - (rows - j) * spacing
    return Block(index, s_min, s_min + length, walls)
