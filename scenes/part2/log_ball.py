"""The log map and the rotation-vector ball: pictures of S³ and of SO(3) = RP³.

Step 1, log q = (θ/2) n̂: all of S³ fills the ball of radius π, the northern hemisphere (q0 ≥ 0) the ball of
radius π/2, and the whole boundary sphere |x| = π is the single point −1.
Step 2, the rotation vector θ n̂ (θ ≤ π, q and −q identified): SO(3) fills the ball of radius π with
antipodal boundary points glued, since a half turn about n̂ is a half turn about −n̂.  A path that
reaches the boundary at π m̂ goes on from −π m̂.
"""

import numpy as np

from pipeline.algebra import projections
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    arrow,
    curve_tube,
    figure,
    great_circle,
    marker,
    palette,
    quaternion,
)

from ._ball import ball_outline, dashed, hemisphere_colours, signed_pieces, sphere_points, steady_camera, unit

PI = np.pi
LINE_AXIS = unit([0.55, -0.25, 0.8])  # step 1: θ from 0 to 4π about this axis
GLUED = [unit([-0.9, -0.2, 0.35]), unit([0.2, -0.5, -0.85])]  # step 2: more glued antipodal pairs
# Two more glued pairs: brown and violet, far (ΔE2000 > 15) from the slate path, the magenta pair and the axis.
PAIR_MATERIALS = [palette.Material("plastic", palette.srgb_to_linear("#8c564b")), "optimal"]
PATH_T = np.linspace(0.0, 1.0, 241)
E1, E2, E3 = unit([1.0, 0.0, 0.25]), unit([0.0, 1.0, 0.0]), unit([-0.25, 0.0, 1.0])


def log_line():
    """Step 1: θ in [0, 4π] about LINE_AXIS, q(θ) and the log-ball points log q."""
    theta = np.linspace(0.0, 4 * PI, 481)
    q = quaternion.from_axis_angle(LINE_AXIS, theta)
    return theta, q, projections.log_ball(q)


def path_quaternions():
    """Step 2: a rotation whose axis m̂(t) swings round while its angle grows from 0.35π to 1.65π."""
    a = 1.6 * PATH_T
    m = np.cos(a)[:, None] * E1 + np.sin(a)[:, None] * E2 + 0.35 * E3
    theta = PI * (0.35 + 1.3 * PATH_T)
    return quaternion.make_continuous(quaternion.from_axis_angle(m, theta))


def rotvec_pieces(q):
    """Rotation vectors of a sign-continuous path, cut where it reaches the boundary |x| = π.

    Returns [points (m, 3)]: each crossing of q0 = 0 (a half turn) ends a piece at π m̂ and starts the next
    at −π m̂, the other representative of the same rotation.  Each run of constant sign is flipped to
    q0 ≥ 0 with the sign of its vector part kept, so its boundary point is the one it reaches."""
    return [quaternion.to_rotvec(s * projections.unball(x, s)) for x, s in signed_pieces(q)]


def crossing(q):
    """The boundary points (π m̂ where the path leaves, −π m̂ where it comes back): list of (exit, entry)."""
    pieces = rotvec_pieces(q)
    return [(a[-1], b[0]) for a, b in zip(pieces[:-1], pieces[1:], strict=True)]


def _inner_wire(radius, material):
    return [great_circle((0, 0, 1), radius=radius, tube_radius=0.024, material=material),
            great_circle(unit([0.3, 1, 0]), radius=radius, tube_radius=0.02, material=material)]


def _camera():
    pts = np.concatenate([sphere_points((0, 0, 0), PI * 1.08), [[0, 0, -PI - 0.7]]])
    return steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=-75, elevation=18), pts)


CAMERA = _camera()


def log_step():
    theta, q, x = log_line()
    objects = [ball_outline(radius=PI, equator="ghost", tube_radius=0.015), _inner_wire(PI / 2, "north"),
               marker((0, 0, 0), radius=0.07, material="marker")]
    # The line leaves the ball at +π n̂ (θ = 2π, q = −1) and comes back from −π n̂: cut it there.
    cut = int(np.argmin(np.abs(theta - 2 * PI)))
    sign = np.where(q[:, 0] >= 0, 1.0, -1.0)
    for a, b in ((0, cut + 1), (cut + 1, len(theta))):
        objects.append(curve_tube(x[a:b], radius=0.085, material="north", colours=hemisphere_colours(sign[a:b]),
                                  name="log_line"))
    for t in (PI, 3 * PI):
        objects.append(marker(projections.log_ball(quaternion.from_axis_angle(LINE_AXIS, t)), radius=0.13,
                              material="marker"))
    objects += [marker(PI * LINE_AXIS, radius=0.16, material="south", name="minus_one"),
                marker(-PI * LINE_AXIS, radius=0.16, material="south", name="minus_one")]
    side = unit(np.cross(LINE_AXIS, [0.0, -1.0, 0.0]))  # off the line, across the view
    labels = [
        Label(r"$\log q=\frac{\theta}{2}\,\hat{\mathbf{n}}$", at=(PI + 0.75, 0, 1.2), size=0.85),
        Label(r"$q=-1$: $\theta=2\pi$, 1 turn", at=1.17 * PI * LINE_AXIS, colour="south", size=0.75),
        Label(r"$q=-1$", at=-1.15 * PI * LINE_AXIS, colour="south", size=0.75),
        Label(r"$\theta=\pi$", at=PI / 2 * LINE_AXIS + 0.45 * side, colour="grey", size=0.75),
        Label(r"$\theta=3\pi$: 1½ turns", at=-PI / 2 * LINE_AXIS - 0.45 * side, colour="grey", size=0.75),
        Label(r"$\theta=0, 4\pi$", at=(0.35, 0, -0.45), colour="grey", size=0.72),
        Label(r"$q_0\geq 0$: $|\mathbf{x}|\leq\pi/2$", at=(PI / 2 + 1.0, 0, -1.3), colour="north", size=0.75),
        Label(r"$|\mathbf{x}|=\pi$: one point", at=(0, 0, -PI - 0.5), colour="south", size=0.85),
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption="S³ fills the ball of radius π; the whole boundary sphere is the point −1")


def rotvec_step():
    q = path_quaternions()
    pieces = rotvec_pieces(q)
    objects = [ball_outline(radius=PI, equator="ghost", tube_radius=0.015),
               marker((0, 0, 0), radius=0.07, material="marker")]
    for pts in pieces:
        objects.append(curve_tube(pts, radius=0.085, material="curve", name="rotvec_path"))
    start = pieces[0][0]
    objects += [arrow((0, 0, 0), start, radius=0.045, material="axis"), marker(start, radius=0.11, material="curve")]
    for exit_, entry in crossing(q):
        objects += [marker(exit_, radius=0.17, material="angle", name="glued"),
                    marker(entry, radius=0.17, material="angle", name="glued"),
                    dashed(exit_, entry, dashes=15, radius=0.03, material="angle")]
    for d, mat in zip(GLUED, PAIR_MATERIALS, strict=True):
        objects += [marker(PI * d, radius=0.15, material=mat, name="glued"),
                    marker(-PI * d, radius=0.15, material=mat, name="glued"),
                    dashed(PI * d, -PI * d, dashes=15, radius=0.025, material=mat)]
    end = pieces[-1][-1]
    tip = end + 0.35 * unit(end - pieces[-1][-6])
    # The path's arrowhead, in black: where the path heads towards the camera the head lies over the slate
    # tube on screen, and a slate head would merge into it.
    objects.append(arrow(end - 0.05 * unit(end - pieces[-1][-6]), tip, radius=0.085, head_radius=0.2,
                         head_length=0.35, material="marker"))
    (exit_, entry), = crossing(q)
    labels = [
        Label(r"$\theta\,\hat{\mathbf{n}}$", at=0.55 * start + (0, 0, 0.35), colour="axis", size=0.9),
        Label(r"$\pi\,\hat{\mathbf{m}}$", at=exit_ * 1.2, colour="angle", size=0.9),
        Label(r"$-\pi\,\hat{\mathbf{m}}$", at=entry * 1.13, colour="angle", size=0.9),
        Label("identity", at=(0.45, 0, -0.3), colour="grey", size=0.75),
        Label(r"$|\theta\,\hat{\mathbf{n}}|=\pi$: antipodes glued", at=(0, 0, -PI - 0.5), size=0.85),
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption="θn̂, θ ≤ π: a path leaving at πm̂ re-enters at −πm̂, the same half turn")


@figure("part2/log_ball", title="The log ball: S³ in radius π, and SO(3) with antipodes glued", steps=2)
def log_ball(step):
    return log_step() if step == 0 else rotvec_step()

