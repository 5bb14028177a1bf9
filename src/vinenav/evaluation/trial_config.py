"""The field trial's settings (``vinenav trial``): budget, condition bins, interval.

A trial counts interventions: each failed run is one, as if the operator walked
over, fixed the robot's situation and started the next block. Its defaults live
here (STYLE.md §5); the README's parameter table is rendered from this class.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from vinenav.io.config import ConfigModel
from vinenav.mission.spec import Scenario


class TrialConfig(ConfigModel):
    """How a trial budgets its runs, bins its conditions and states its interval."""

    scenario: Scenario = Field(
        "standard", description="the scenario every run of a trial drives (§4.2.3)"
    )
    timeout_s_per_m: float = Field(
        4.0,
        gt=0.0,
        le=100.0,
        description="s of sim time per metre of the world's nominal path (rows + turns): "
        "twice what the robot needs at its ~0.45 m/s; a run over it is a timeout",
    )
    timeout_base_s: float = Field(
        120.0, ge=0.0, le=10_000.0, description="s of sim time added to every run's budget"
    )
    heading_bin_deg: float = Field(
        45.0,
        gt=0.0,
        le=180.0,
        description="deg, width of a heading bin of the row axis (heading modulo 180°)",
    )
    curvature_edges_1pm: tuple[float, ...] = Field(
        (0.005, 0.015),
        description="1/m, |curvature| bin edges: straight < 0.005 ≤ gentle < 0.015 ≤ curved",
    )
    confidence: float = Field(
        0.95, gt=0.5, lt=1.0, description="level of the MDBI interval (exact Poisson, Garwood)"
    )
    max_runs: int = Field(
        10_000,
        ge=1,
        le=1_000_000,
        description="runs per algorithm at most: a trial whose runs drive ~0 km still ends",
    )
    worst_runs: int = Field(10, ge=0, le=100, description="worst runs drawn in report.md")

    @model_validator(mode="after")
    def _sorted_edges(self) -> TrialConfig:
        edges = self.curvature_edges_1pm
        if list(edges) != sorted(edges) or any(e <= 0.0 for e in edges):
            raise ValueError("curvature_edges_1pm must be positive and increasing")
        return self
