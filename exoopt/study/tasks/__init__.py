"""Task kinds a study can run: each module holds its config section and its case function.

To add a task: a module with a ``Strict`` config class whose ``kind`` field is
a unique literal and a ``run(study) -> CaseResult`` function; add both below.
"""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import Field

from . import gait

#: kind -> (config class, case function)
TASKS = {"gait": (gait.GaitTask, gait.run)}

Task = Annotated[Union[tuple(cls for cls, _ in TASKS.values())], Field(discriminator="kind")]
