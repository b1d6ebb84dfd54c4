"""Two more flat pictures of S³: stereographic and gnomonic projection, side by side.

The same two objects in both: a one-parameter rotation (θ about a fixed n̂, θ from −THETA_MAX to THETA_MAX)
and a slerp arc between two frames, with the whole great circle it lies on drawn thin.
Left, stereographic from −1 (x = q⃗/(1 + q0), conformal): the rotation is the segment tan(θ/4) n̂ of a line
through 0; the great circle of the slerp is a round circle (circles stay circles).  The unit sphere is q0 = 0.
Right, gnomonic (x = q⃗/q0): the rotation is tan(θ/2) n̂, still a line through 0, and the great circle of
the slerp is a straight line (great circles become lines); q0 = 0 is at infinity, so the lines are cut at
|x| = LIMIT.  The unit sphere here is q0 = 1/√2, the quarter turns.
"""

import numpy as np

from pipeline.algebra import projections
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, marker, quaternion

from ._ball import ball_outline, sphere_points, steady_camera, unit

AXIS = unit([0.35, -0.3, 0.88])
THETA_MAX = 0.72 * np.pi  # the rotation line runs over θ in [−THETA_MAX, THETA_MAX]
# The slerp: two frames on one great circle cos φ U + sin φ W, whose q0 = 0.75 cos φ never reaches −1.
_E1, _E2 = unit([1.0, 0.15, 0.2]), unit([-0.1, 0.25, 1.0])
U = np.concatenate([[0.75], np.sqrt(1 - 0.75**2) * _E1])
W = np.concatenate([[0.0], unit(_E2 - (_E2 @ _E1) * _E1)])
PHI_A, PHI_B = np.radians(-40.0), np.radians(30.0)
QA, QB = np.cos(PHI_A) * U + np.sin(PHI_A) * W, np.cos(PHI_B) * U + np.sin(PHI_B) * W
STEREO_C, GNOMON_C = np.array([-2.1, 0.0, 0.0]), np.array([2.1, 0.0, 0.0])
SCALE = 1.0  # drawn units per unit of x
LIMIT = 1.9  # the gnomonic lines are cut at |x| = LIMIT


def rotation_line(n=181):
    """θ (n,) and q(θ) = (cos θ/2, n̂ sin θ/2) (n, 4) for θ in [−THETA_MAX, THETA_MAX]."""
    theta = np.linspace(-THETA_MAX, THETA_MAX, n)
    return theta, quaternion.from_axis_angle(AXIS, theta)


def slerp_arc(n=96):
    """slerp(q_a, q_b, t), t in [0, 1]: (n, 4)."""
    return quaternion.slerp(QA, QB, np.linspace(0.0, 1.0, n))


def great_circle(phi):
    """Points cos φ U + sin φ W of the slerp's great circle at angles phi: (len(phi), 4)."""
    phi = np.asarray(phi, float)
    return np.cos(phi)[:, None] * U + np.sin(phi)[:, None] * W


def gnomonic_circle(n=400):
    """The gnomonic image of the great circle, cut at |x| <= LIMIT: (m, 3), ordered along the line."""
    phi = np.linspace(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3, n)  # q0 > 0 (−q gives the same points)
    x = projections.gnomonic(great_circle(phi))
    return x[np.linalg.norm(x, axis=1) <= LIMIT]


def _camera():
    pts = [sphere_points(STEREO_C, 1.05), sphere_points(GNOMON_C, 1.05), STEREO_C + (0, 0, -1.5),
           GNOMON_C + (0, 0, -1.5), STEREO_C + (0, 0, 2.3)]
    pts += [GNOMON_C + SCALE * gnomonic_circle()[[0, -1]], [GNOMON_C + LIMIT * AXIS, GNOMON_C - LIMIT * AXIS]]
    _, q = rotation_line()
    pts.append(STEREO_C + SCALE * projections.stereographic(q)[[0, -1]])
    pts.append(STEREO_C + SCALE * projections.stereographic(great_circle(np.linspace(0, 2 * np.pi, 64))))
    return steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=14),
                         np.concatenate([np.atleast_2d(p) for p in pts]))


CAMERA = _camera()


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0186 estimated;
# 0.0152 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part2/other_projections", title="Stereographic and gnomonic projections of S³",
        samples={"final": 8})
def other_projections():
    _, q_line = rotation_line()
    arc = slerp_arc()
    objects, labels = [], []
    for c, project, circle in (
        (STEREO_C, projections.stereographic,
         projections.stereographic(great_circle(np.linspace(0, 2 * np.pi, 257)[:-1]))),
        (GNOMON_C, projections.gnomonic, gnomonic_circle()),
    ):
        stereo = c is STEREO_C
        objects += [ball_outline(c, 1.0, equator="ghost"), marker(c, radius=0.05, material="marker", name="one")]
        objects.append(curve_tube(c + SCALE * project(q_line), radius=0.035, material="axis", name="rotation"))
        objects.append(curve_tube(c + SCALE * circle, radius=0.014, closed=stereo, material="curve",
                                  name="great_circle"))
        objects.append(curve_tube(c + SCALE * project(arc), radius=0.045, material="angle", name="slerp"))
        ends = c + SCALE * project(np.array([QA, QB]))
        objects += [marker(p, radius=0.075, material="marker", name="key") for p in ends]
        labels += [Label(r"$q_a$", at=ends[0] + (0.26, 0, -0.1), colour="angle", size=0.75),
                   Label(r"$q_b$", at=ends[1] + (0.26, 0, 0.05), colour="angle", size=0.75),
                   Label(r"$1$", at=c + (0.16, 0, -0.14), colour="grey", size=0.7)]
    top = (0, 0, 2.2)
    labels += [
        Label(r"stereographic $\vec{\mathbf{q}}/(1+q_0)$", at=STEREO_C + top, size=0.85),
        Label("circles stay circles", at=STEREO_C + (0, 0, -1.3), colour="grey", size=0.75),
        Label(r"gnomonic $\vec{\mathbf{q}}/q_0$", at=GNOMON_C + top, size=0.85),
        Label("great circles become lines", at=GNOMON_C + (0, 0, -1.3), colour="grey", size=0.75),
        Label(r"$\tan\frac{\theta}{4}\,\hat{\mathbf{n}}$", at=STEREO_C + 1.25 * AXIS + (0.28, 0, 0), colour="axis",
              size=0.8),
        Label(r"$\tan\frac{\theta}{2}\,\hat{\mathbf{n}}$", at=GNOMON_C + 1.5 * AXIS + (0.3, 0, 0), colour="axis",
              size=0.8),
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption="gold: turns about one axis; magenta: slerp on its great circle (thin)")
