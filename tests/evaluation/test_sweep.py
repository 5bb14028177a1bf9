"""The any-vineyard sweep's covering design and its world files (issue 12)."""

from __future__ import annotations

import itertools

from vinenav.evaluation.sweep import FACTORS, covering_design, covering_runs, world_document
from vinenav.world import World, WorldConfig


def test_every_pair_of_levels_is_in_some_world() -> None:
    design = covering_design()
    for a, b in itertools.combinations(FACTORS, 2):
        seen = {(c.level(a), c.level(b)) for c in design}
        wanted = set(itertools.product(FACTORS[a], FACTORS[b]))
        assert wanted <= seen, (a, b, wanted - seen)
    # far fewer than the 1440 combinations; heading × curvature is crossed in full
    assert len(design) == 30
    assert len({c.name for c in design}) == len(design)


def test_the_design_is_the_same_every_time() -> None:
    assert covering_design() == covering_design()


def test_every_world_of_the_design_loads_with_its_conditions() -> None:
    for cond in covering_design():
        world = World.from_config(WorldConfig.model_validate(world_document(cond)))
        v = world.config.vineyard
        assert (v.heading_deg, v.curvature_1pm, v.row_spacing_m) == (
            cond.heading_deg,
            cond.curvature_1pm,
            cond.row_spacing_m,
        )
        assert len(world.blocks) == (2 if cond.neighbour else 1)


def test_the_suites_runs_pair_every_algorithm_with_every_level() -> None:
    runs = covering_runs(("gnss", "lidar", "hybrid"))
    for factor, levels in FACTORS.items():
        seen = {(c.level(factor), a) for c, a in runs}
        assert seen == set(itertools.product(levels, ("gnss", "lidar", "hybrid"))), factor
    for a, b in itertools.combinations(FACTORS, 2):
        seen = {(c.level(a), c.level(b)) for c, _alg in runs}
        assert seen == set(itertools.product(FACTORS[a], FACTORS[b])), (a, b)
