"""Bounds of the tool interface, shared by validation and by the handlers that move the robot.

These are the paper's local-motion bounds: a drag or preview shift moves at most 3 cm along
an axis (8 cm upwards) and 8 cm in total along a diagonal; rotations are at most 10 degrees
per call.
"""

#: Largest horizontal or downward displacement of one local move / preview shift component (m).
MAX_AXIS_STEP_M = 0.03
#: Largest upward (+z in the base frame) displacement of one local move / preview shift (m).
MAX_UP_STEP_M = 0.08
#: Largest total displacement of a diagonal drag (m).
MAX_DIAGONAL_STEP_M = 0.08
#: Largest rotation of one rotate_tcp_delta / rotate_preview call (degrees).
MAX_ROTATION_DEG = 10.0
#: Largest component of a preview_pose offset from its anchor point (m); catches unit slips (mm vs m).
MAX_POSE_OFFSET_M = 0.5
#: Accepted norm range of a quaternion before it is normalised by the handler.
QUATERNION_NORM_RANGE = (0.9, 1.1)
#: Selection limits of the Skill Agent's reporting functions.
MAX_SKILL_STATES = 2
MAX_SKILL_REASON_CHARS = 240
MAX_SKILL_STATEMENTS = 2
MAX_SKILL_STATEMENT_CHARS = 120
