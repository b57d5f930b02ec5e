"""Grasp proposals: a region's points to ranked parallel-gripper grasp seeds.

The sampler (:mod:`~waa.perception.grasps.propose`), its settings and seeds
(:mod:`~waa.perception.grasps.types`), the candidate generators, the fit and collision checks and the
gripper's box model. The top sub-room of perception: it may import grounding (regions and their errors),
sources and the room's exceptions (:mod:`waa.perception.errors`); nothing else in the room imports it.
"""
