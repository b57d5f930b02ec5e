"""A small fake episode for the trace tests (images, states, calls shaped like the real ones)."""

import numpy as np

from waa.tools import Feedback, ToolCall


def canvas(i: int) -> np.ndarray:
    """A 24x32 RGB image that differs per turn."""
    img = np.zeros((24, 32, 3), dtype=np.uint8)
    img[..., 0] = i * 40
    img[i, :, 1] = 255
    return img


def fake_state(i: int) -> dict:
    """Shaped like SimWorld.get_state(): scalars plus long float lists."""
    return {
        "task": "robosuite/lift",
        "init_index": 0,
        "mujoco": [0.1 * i + 1e-12 * k for k in range(40)],
        "q_hold": [0.0, -0.5, 0.0, -2.1, 0.0, 1.6, 0.78],
        "gripper_closed": bool(i % 2),
    }


def turn_kwargs(i: int) -> dict:
    call = ToolCall("rotate_tcp_delta", '{"angle_deg": 5}', arguments={"angle_deg": 5.0}, tool_class="execution")
    fb = Feedback(ok=True, message=f"rotated 5 deg (turn {i})", data={"yaw": np.float64(0.1 * i)}, moved_robot=True)
    return {
        "prompt": f"TASK: lift the cube\nturn {i}",
        "call": call,
        "feedback": fb,
        "canvas": canvas(i),
        "state": fake_state(i),
        "context": {"turn": i, "physical_ops": i - 1},
        "timing": {"observe_s": 0.2, "tool_s": 0.5},
        "usage": {"prompt_tokens": 100, "completion_tokens": 10},
        "pilot_output": "OBSERVED: cube\nINTENT: rotate",
    }
