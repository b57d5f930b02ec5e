"""A world whose scene is rebuilt from a recorded MuJoCo model (a robosuite demonstration's own).

robosuite draws parts of a scene when it builds the model (Lift's cube size, for one), so a
state recorded in one build does not fit another: its demonstration files keep the model XML
with every demonstration (``data/demo_N.attrs["model_file"]``). Replaying such a state needs
that model; robosuite's own playback loads it with ``reset_from_xml_string``, and so does this.

The XML is loaded as given. A caller that got it from elsewhere checks it first: it must name
no file but the installed robosuite / LIBERO assets (``waa.skills.demos.model_xml`` does that for
demonstration files).
"""

from __future__ import annotations

from waa.world.errors import SimulatorError, WorldError
from waa.world.factory import make_world
from waa.world.sim import SimWorld, SimWorldConfig


def load_model_xml(world: SimWorld, xml: str) -> None:
    """Replace the scene of ``world``'s loaded task with the model ``xml`` (same task, same robot).

    Raises:
        SimulatorError: If the model does not load or does not fit the task's environment (another
            robot, missing objects); the world is closed then.
    """
    try:
        world.reload_model(xml)
    except WorldError:
        raise
    except Exception as exc:  # robosuite and MuJoCo errors carry little context
        world.close()
        raise SimulatorError(f"the recorded model does not load into {world.task.name}: {exc!r}") from exc


def make_recorded_world(task: str, xml: str, config: SimWorldConfig | None = None) -> SimWorld:
    """A world of ``task`` whose scene is the recorded model ``xml`` (see the module docstring).

    Raises:
        WorldError: For an unknown task, a world that is no MuJoCo world, or a model that does not fit.
    """
    world = make_world(task, 0, config)
    if not isinstance(world, SimWorld):
        world.close()
        raise WorldError(f"{task} is run by {type(world).__name__}, which cannot load a recorded model")
    load_model_xml(world, xml)
    return world
