"""Grounding: words to a segmented region or a 3-D anchor in the current scene.

The backend interface, errors and registry (:mod:`~waa.perception.grounding.base`), what they answer
(:mod:`~waa.perception.grounding.types`), the ``sim``, ``vlm`` and ``human`` backends, and their helpers:
query words, box lifting, the simulator's entities, names, queries and views. It imports the sources
sub-room (labels, the renderer, state keys), the room's exceptions (:mod:`waa.perception.errors`) and the
floors below perception, never grasps.
"""
