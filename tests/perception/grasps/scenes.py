"""Synthetic point clouds for grasp tests (boxes, dishes, bowls, bottles and handles on a table),
and the check that :func:`~waa.perception.grasps.propose.propose_grasps` answers as its reference copy."""

import numpy as np
from scipy.spatial.transform import Rotation

from tests.perception.grasps import reference
from waa.perception.grasps.propose import NoGraspError, propose_grasps
from waa.perception.grounding.types import Region
from waa.world.camera import Camera

#: Tolerance of the comparison with the reference (m, rad, score units): the arithmetic is the same.
TOL = 1e-12


def _outcome(fn, region, config, scene):
    try:
        return fn(region, config, scene)
    except NoGraspError as e:
        return f"NoGraspError: {e}"


def assert_matches_reference(region, config=None, scene=None):
    """The package's seeds for ``region`` are the reference's: the same kinds, descriptions
    and order, poses, widths, clearances and scores within :data:`TOL` (or the same refusal).

    Returns:
        The package's seeds, or the refusal's message.
    """
    new = _outcome(propose_grasps, region, config, scene)
    old = _outcome(reference.propose_grasps, region, config, scene)
    if isinstance(new, str) or isinstance(old, str):
        assert new == old
        return new
    assert [s.description for s in new] == [s.description for s in old]
    for a, b in zip(new, old, strict=True):
        assert (a.kind, a.region) == (b.kind, b.region)
        for name in ("position", "quat_xyzw", "approach", "closing"):
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=TOL, err_msg=name)
        for name in ("width", "depth", "yaw_deg", "clearance", "score"):
            assert abs(getattr(a, name) - getattr(b, name)) <= TOL, (name, getattr(a, name), getattr(b, name))
    return new


def synthetic_region(points, context, label="box"):
    """An object region made of ``points`` with ``context`` as the scene around it."""
    cam = Camera.look_at("v", [1.0, 0.0, 1.0], [0.5, 0.0, 0.0], 32, 32, 50)
    points = np.asarray(points, float).reshape(-1, 3)
    centroid = points.mean(axis=0) if len(points) else np.zeros(3)
    return Region("q", label, "object", points, centroid, cam, np.zeros((32, 32), bool), None, context)


def box_points(centre, size, yaw_deg, step=0.003):
    """Surface samples of a box resting on z = 0 (top and four sides)."""
    sx, sy, sz = size
    g = np.arange(-0.5, 0.5 + 1e-9, step / max(size))
    pts = []
    for a in g:
        for b in g:
            pts += [[a * sx, b * sy, sz], [a * sx, 0.5 * sy, (b + 0.5) * sz], [a * sx, -0.5 * sy, (b + 0.5) * sz]]
            pts += [[0.5 * sx, a * sy, (b + 0.5) * sz], [-0.5 * sx, a * sy, (b + 0.5) * sz]]
    pts = np.array(pts)
    R = Rotation.from_euler("z", yaw_deg, degrees=True).as_matrix()
    return pts @ R.T + centre


def table(centre, half=0.2, step=0.004):
    """A square of table surface at z = 0 around ``centre``."""
    g = np.arange(-half, half, step)
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel() + centre[0], yy.ravel() + centre[1], np.zeros(xx.size)])


def dish_points(centre, radius=0.069, floor=0.0065, rim=0.019, step=0.003):
    """Upper surface of a shallow dish resting on z = 0: a flat floor out to 0.7 r, rising to the rim."""
    g = np.arange(-radius, radius + 1e-9, step)
    xx, yy = np.meshgrid(g, g)
    r = np.hypot(xx, yy)
    keep = r <= radius
    z = floor + np.clip((r - 0.7 * radius) / (0.3 * radius), 0.0, 1.0) * (rim - floor)
    return np.column_stack([xx[keep] + centre[0], yy[keep] + centre[1], z[keep]])


def cylinder_points(centre, radius, height, step=0.003):
    """Side and top of an upright cylinder resting on z = 0 (a bottle, a can)."""
    n = max(int(2 * np.pi * radius / step), 8)
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    z = np.arange(0.0, height + 1e-9, step)
    aa, zz = np.meshgrid(a, z)
    side = np.column_stack([radius * np.cos(aa.ravel()), radius * np.sin(aa.ravel()), zz.ravel()])
    g = np.arange(-radius, radius + 1e-9, step)
    xx, yy = np.meshgrid(g, g)
    inside = np.hypot(xx, yy) <= radius
    top = np.column_stack([xx[inside], yy[inside], np.full(inside.sum(), height)])
    return np.concatenate([side, top]) + [centre[0], centre[1], 0.0]


def bowl_points(centre, radius=0.06, height=0.05, wall=0.004, step=0.003):
    """A hollow bowl on z = 0: an outer and an inner wall joined at the rim, and a floor."""
    outer = cylinder_points(centre, radius, height, step)
    outer = outer[outer[:, 2] < height - 1e-9]
    inner = cylinder_points(centre, radius - wall, height, step)
    inner = inner[(inner[:, 2] > 0.01) & (inner[:, 2] < height - 1e-9)]
    floor = cylinder_points(centre, radius - wall, 0.01, step)
    floor = floor[np.isclose(floor[:, 2], 0.01)]
    a = np.linspace(0.0, 2 * np.pi, max(int(2 * np.pi * radius / step), 8), endpoint=False)
    rim = np.column_stack(
        [(radius - 0.5 * wall) * np.cos(a), (radius - 0.5 * wall) * np.sin(a), np.full(a.size, height)]
    )
    return np.concatenate([outer, inner, floor, rim + [centre[0], centre[1], 0.0]])


def handle_scene(centre, length=0.1, bar=0.012, standoff=0.03, step=0.003):
    """A horizontal bar (a drawer handle) along y, ``standoff`` in front (-x) of a vertical wall.

    Returns:
        ``(bar points, wall points)``.
    """
    y = np.arange(-0.5 * length, 0.5 * length + 1e-9, step)
    s = np.arange(-0.5 * bar, 0.5 * bar + 1e-9, step)
    yy, ss = np.meshgrid(y, s)
    faces = [
        np.column_stack([np.full(yy.size, -0.5 * bar), yy.ravel(), ss.ravel()]),
        np.column_stack([ss.ravel(), yy.ravel(), np.full(yy.size, 0.5 * bar)]),
        np.column_stack([ss.ravel(), yy.ravel(), np.full(yy.size, -0.5 * bar)]),
    ]
    handle = np.concatenate(faces) + centre
    gy, gz = np.meshgrid(np.arange(-0.2, 0.2, 0.004), np.arange(-0.15, 0.15, 0.004))
    wall = np.column_stack([np.full(gy.size, 0.5 * bar + standoff), gy.ravel(), gz.ravel()]) + centre
    return handle, wall


def clutter(rng, centre, n, keep_out=0.07):
    """``n`` boxes of random size and yaw on the table, none within ``keep_out`` of ``centre``."""
    out = []
    while len(out) < n:
        xy = centre[:2] + rng.uniform(-0.2, 0.2, 2)
        if np.linalg.norm(xy - centre[:2]) < keep_out:
            continue
        size = rng.uniform([0.02, 0.02, 0.02], [0.08, 0.08, 0.12])
        out.append(box_points([xy[0], xy[1], 0.0], tuple(size), float(rng.uniform(0, 180)), 0.004))
    return np.concatenate(out) if out else np.zeros((0, 3))
