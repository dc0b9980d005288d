"""Task kinds a study can run: each module holds its config section and its case function.

To add a task: a module with a ``Strict`` config class whose ``kind`` field is
a unique literal and a ``run(study) -> CaseResult`` function; add both below.
"""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import Field

from . import gait, hydraulic, sit_to_stand

#: kind -> (config class, case function)
TASKS = {
    "gait": (gait.GaitTask, gait.run),
    "sit_to_stand": (sit_to_stand.SitToStandTask, sit_to_stand.run),
    "squat_timing": (sit_to_stand.SquatTimingTask, sit_to_stand.run_squat),
    "hydraulic_squat": (hydraulic.HydraulicSquatTask, hydraulic.run),
}

Task = Annotated[Union[tuple(cls for cls, _ in TASKS.values())], Field(discriminator="kind")]
