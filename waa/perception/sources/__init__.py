"""Point-cloud sources: a world's current state as coloured base-frame points with a label per point.

The source interface and registry (:mod:`~waa.perception.sources.base`), the ``sim`` and ``rgbd``
sources, and what they need to render and label a cloud: the one-pass RGB-D renderer and its second
thread, the forward-kinematics robot surface and image-space robot mask, the point labels and the
``sim`` source's moving parts. The bottom sub-room of perception: it imports the room's exceptions
(:mod:`waa.perception.errors`) and the floors below perception, never grounding or grasps.
"""
