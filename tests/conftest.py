"""Suite-wide test settings.

Hypothesis: no per-example deadline (the 2-core CI machine is shared, and a slow
example is not a failure), and under CI the examples are derandomised so a red
build can be reproduced exactly from the same commit.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "vinenav",
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "vinenav-ci",
    parent=settings.get_profile("vinenav"),
    derandomize=True,
    print_blob=True,
)
settings.load_profile("vinenav-ci" if os.environ.get("CI") else "vinenav")
