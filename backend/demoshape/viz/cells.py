"""The grid of a block over two features on the 3D page's floor.

The grid of a block over two features on the 3D page's floor: one tile per cell, labelled
with its count against its target.

Tiles lie in the valid area's frame (which moves with the robot in x and y and turns with it),
a little above the distance stripes. Lateral offsets are world y from the robot, as the
instruction measures them (its y = the target area's minus the lateral centre, in both tasks),
so a task thrown against x, whose frame is turned around, draws them mirrored in that frame. A
tile's shade says how full the cell is: grey while empty, greener as it fills, red once over its
target; the cell asked for is yellow. The price of drawing in the valid area's frame: the tiles
follow the drawn robot, so while it drives to its next position they travel with it.
"""

from __future__ import annotations

import viser

from demoshape.viz.state import CellsView, VizState

_HEIGHT = 0.006
_GAP_M = 0.01
_EMPTY = (203, 213, 225)
_FULL = (34, 197, 94)
_OVER = (220, 38, 38)
_ASKED = (250, 204, 21)


def cell_colour(count: int, target: int, asked: bool) -> tuple[int, int, int]:
    """A tile's colour: asked (yellow), over its target (red), else grey to green as it fills."""
    if asked:
        return _ASKED
    if count > target:
        return _OVER
    share = 1.0 if target == 0 else count / target
    r, g, b = (round(e + (f - e) * share) for e, f in zip(_EMPTY, _FULL, strict=True))
    return r, g, b


def cell_label(count: int, target: int) -> str:
    """What a tile says: its valid throws against its target."""
    return f"{count}/{target}"


def cell_centre(state: VizState, cells: CellsView, k: int) -> tuple[float, float]:
    """Where cell ``k``'s tile lies in the valid area's frame (turned with the robot)."""
    i, j = divmod(k, cells.n_lateral)
    x = state.valid_range_m[0] + (i + 0.5) * state.interval_m
    lateral = cells.lateral_range_m[0] + (j + 0.5) * cells.lateral_interval_m
    return x, state.direction * lateral


class CellsOverlay:
    """The tiles and their labels, made on first use and hidden for a one-feature block."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self.tiles: list[viser.BoxHandle] = []
        self.labels: list[viser.LabelHandle] = []

    def draw(self, state: VizState) -> None:
        """Show ``state``'s cells (hide every tile when it has none)."""
        cells = state.cells
        n = 0 if cells is None else len(cells.counts)
        if cells is not None:
            self._ensure(n)
            for k in range(n):
                self._draw_cell(state, cells, k)
        for k, (tile, label) in enumerate(zip(self.tiles, self.labels, strict=True)):
            tile.visible = label.visible = k < n

    def _ensure(self, n: int) -> None:
        scene = self.server.scene
        while len(self.tiles) < n:
            k = len(self.tiles)
            self.tiles.append(scene.add_box(f"/valid_area/cell_{k}", color=_EMPTY))
            self.labels.append(
                scene.add_label(f"/valid_area/cell_{k}_label", "", font_screen_scale=0.8)
            )

    def _draw_cell(self, state: VizState, cells: CellsView, k: int) -> None:
        x, y = cell_centre(state, cells, k)
        tile, label = self.tiles[k], self.labels[k]
        tile.position = (x, y, _HEIGHT)
        tile.dimensions = (
            state.interval_m - _GAP_M,
            cells.lateral_interval_m - _GAP_M,
            _HEIGHT,
        )
        count, target = cells.counts[k], cells.target_counts[k]
        tile.color = cell_colour(count, target, k == cells.asked)
        label.position = (x, y, 2 * _HEIGHT)
        label.text = cell_label(count, target)
