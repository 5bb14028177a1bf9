"""Generate the README's parameter tables from the typed configs (STYLE.md §5).

The configs are the only home of the defaults; the README's tables are rendered
from them, and ``tests/test_readme.py`` fails when the two drift apart.

    python -m tools.readme_params          # rewrite the README section
    python -m tools.readme_params --check  # exit 1 if the README is stale
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

from vinenav.io.config import ConfigModel, params_table

README = Path(__file__).resolve().parents[1] / "README.md"
BEGIN = "<!-- section:parameters -->"
END = "<!-- /section:parameters -->"

#: (title, "module:Class", what it configures), in the order the README shows them.
SECTIONS: tuple[tuple[str, str, str], ...] = (
    ("World file", "vinenav.world.config:WorldConfig", "keys of a world YAML file"),
    (
        "World generator",
        "vinenav.world.generator_config:GeneratorConfig",
        "vinenav world generate: each profile's intervals, difficulty t = u^(1/lean)",
    ),
    ("Simulator", "vinenav.sim.config:SimConfig", "robot, LiDAR, odometry, IMU, GNSS models"),
    ("Perception", "vinenav.perception.config:PerceptionConfig", "row lines, §3.2.2, §3.4.4"),
    (
        "Localization",
        "vinenav.localization.config:LocalizationConfig",
        "EKF odom and map filters",
    ),
    ("Navigation", "vinenav.navigation.config:NavigatorConfig", "Nav2 Humble names"),
    (
        "Mission",
        "vinenav.mission.config:MissionConfig",
        "rates, budget, row tuning, gnss_degraded, §4.2.2",
    ),
    (
        "Field trial",
        "vinenav.evaluation.trial_config:TrialConfig",
        "vinenav trial: run budget, condition bins, MDBI interval",
    ),
    ("Live view", "vinenav.live.config:LiveConfig", "run --live, replay --live"),
    (
        "DDS bridge",
        "vinenav.bridge.config:BridgeConfig",
        "vinenav drive and vinenav robot: watchdog, loop, exit; docs/robot.md",
    ),
)


def _load(ref: str) -> type[ConfigModel]:
    module, name = ref.split(":")
    cls = getattr(importlib.import_module(module), name)
    if not (isinstance(cls, type) and issubclass(cls, ConfigModel)):
        raise TypeError(f"{ref} is not a ConfigModel")
    return cls


def render() -> str:
    """The full text between the README's parameter markers."""
    parts = [
        "Generated from the typed configs by `python -m tools.readme_params`; "
        "every default lives in one place, the config class."
    ]
    for title, ref, what in SECTIONS:
        cls = _load(ref)
        parts.append(f"### {title} — `{cls.__name__}` ({what})\n\n{params_table(cls)}")
    return "\n\n".join(parts)


def updated(text: str) -> str:
    """``text`` with its parameter section replaced by :func:`render`."""
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    return f"{head}{BEGIN}\n{render()}\n{END}{tail}"


def main(argv: list[str]) -> int:
    """Rewrite the README section, or with ``--check`` report whether it is stale."""
    text = README.read_text(encoding="utf-8")
    new = updated(text)
    if "--check" in argv:
        if new != text:
            print("README parameter tables are stale: run python -m tools.readme_params")
            return 1
        return 0
    README.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
