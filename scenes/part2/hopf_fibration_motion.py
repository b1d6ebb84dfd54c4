"""Animation: the Hopf fibration filling in, as a base point p sweeps circles of latitude on S².

The gold fibre is the fibre over the moving point p: every frame q with R(q) x̂ = p, a great circle of S³,
stereographically projected from −1 to a circle (the still ``part2/hopf_fibration`` explains it).  p
sweeps one circle of latitude about x̂ and leaves the fibres over eight points of it behind: they fill a
torus.  Then p runs down a meridian to a second latitude (six fibres: a torus inside the first) and up to
a third, sweeping half of it (six fibres of an outer torus, half drawn so the inner ones stay in view).
Every fibre links every other once.  p moves at constant speed on S²; its track is drawn on the small S².

One scene structure for every frame (docs/design.md §5): a fibre that has not appeared yet is present as
a tiny circle inside the opaque base sphere, with its base marker; track pieces not yet started are
hair-thin stubs.
"""

import numpy as np

from pipeline.algebra import hopf, projections
from pipeline.scene import (
    Label,
    Stage,
    curve_tube,
    figure,
    growing_segment,
    marker,
    motion_frame,
    palette,
    sphere,
    sphere_curve,
)

from .hopf_fibration import (
    BASE_AT,
    BASE_MAT,
    BASE_R,
    CAMERA,
    COUNTS,
    HUES,
    LATITUDES,
    SAMPLES,
    M,
    colour_of,
    latitude_points,
)

FRAMES = 120
LON0 = np.radians(-60.0)  # p starts (and changes latitude) at this longitude about x̂
# The sweep: (latitude index into LATITUDES, fibres over the full circle, fraction of the circle swept),
# the middle latitude first, then the inner, then half of the outer.
SWEEPS = ((1, COUNTS[1], 1.0), (0, COUNTS[0], 1.0), (2, COUNTS[2], 0.5))
FIBRE_R, MOVING_R = 0.035, 0.05
HIDDEN = 1e-3  # radius of a fibre that has not appeared: inside the base sphere, out of sight
MOVING = "axis"  # gold: the moving fibre and its base point
STILLS = (0.3, 1.0)


def on_sphere(lat, lon):
    """Points (…, 3) of the unit S² at latitude `lat` about x̂ and longitude `lon` (from ŷ towards ẑ)."""
    lat, lon = np.broadcast_arrays(np.asarray(lat, float), np.asarray(lon, float))
    return np.stack([np.sin(lat), np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon)], axis=-1)


def legs():
    """The base point's path as legs [(kind, lat or lon, start, end, arclength start, arclength end)]:
    circles of latitude ("lat", lat, lon0, lon1) and meridian runs ("lon", lon, lat0, lat1)."""
    out, at, lat_prev = [], 0.0, None
    for j, _, frac in SWEEPS:
        lat = LATITUDES[j]
        if lat_prev is not None:
            out.append(("lon", LON0, lat_prev, lat, at, at + abs(lat - lat_prev)))
            at = out[-1][-1]
        out.append(("lat", lat, LON0, LON0 + 2 * np.pi * frac, at, at + np.cos(lat) * 2 * np.pi * frac))
        at, lat_prev = out[-1][-1], lat
    return out


LEGS = legs()
LENGTH = LEGS[-1][-1]


def leg_point(leg, a):
    """Points (m, 3) of a leg at arclengths a (m,) from the path's start (clipped to the leg)."""
    kind, fixed, v0, v1, a0, a1 = leg
    v = v0 + (v1 - v0) * np.clip((np.asarray(a, float) - a0) / (a1 - a0), 0.0, 1.0)
    return on_sphere(fixed, v) if kind == "lat" else on_sphere(v, fixed)


def base_point(t: float) -> np.ndarray:
    """p at animation time t: arclength LENGTH·t along the legs (constant speed on S²)."""
    a = LENGTH * float(t)
    leg = next((g for g in LEGS if a <= g[-1]), LEGS[-1])
    return leg_point(leg, [a])[0]


def fibre_bases():
    """The base points of the fibres left behind, (k, 3), with the arclength at which p reaches each
    (k,) and the latitude index of each (k,)."""
    pts, when, which = [], [], []
    circles = [g for g in LEGS if g[0] == "lat"]
    for (j, n, frac), leg in zip(SWEEPS, circles, strict=True):
        lon = LON0 + 2 * np.pi * (np.arange(int(round(n * frac))) + 0.5) / n
        pts.append(on_sphere(LATITUDES[j], lon))
        when.append(leg[4] + np.cos(LATITUDES[j]) * (lon - LON0))
        which += [j] * len(lon)
    return np.concatenate(pts), np.concatenate(when), np.array(which)


def projected_fibre(p) -> np.ndarray:
    """The fibre over p (3,), stereographically projected and turned for display: (SAMPLES, 3)."""
    return projections.stereographic(hopf.fibre(p, SAMPLES)) @ M.T


def _hidden_circle():
    a = np.linspace(0.0, 2 * np.pi, SAMPLES, endpoint=False)
    return BASE_AT + HIDDEN * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)


def appeared(t: float) -> np.ndarray:
    """Which of the fibres p has reached at time t, (k,) bool."""
    return fibre_bases()[1] <= LENGTH * float(t) + 1e-12


# Sample budget: at 16 spp its noisiest still scored mean FLIP 0.0326 at ci, above the bar of 0.02
# (bench/bench_clean.py; README, Time to a clean slide).
@figure("part2/hopf_fibration_motion", title="Hopf fibres appear as p sweeps circles of latitude",
        steps=len(STILLS), frames=FRAMES, fps=30,
        samples={"draft": 64, "final": 64})
def hopf_fibration_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _on_base(p):
    return BASE_AT + BASE_R * 1.01 * (np.asarray(p) @ M.T)


def _stage(t):
    a = LENGTH * float(t)
    p = base_point(t)
    pts, _, which = fibre_bases()
    shown = appeared(t)
    objects = [sphere(BASE_AT, BASE_R, material=BASE_MAT),
               sphere_curve(BASE_AT + BASE_R * latitude_points(0.0) @ M.T, radius=BASE_R, center=BASE_AT,
                            tube_radius=0.008, closed=True, material="ghost")]
    for leg in LEGS:  # p's track on S², grown leg by leg
        track = growing_segment(lambda s, leg=leg: _on_base(leg_point(leg, s)), leg[4], leg[5], a, samples=64)
        objects.append(curve_tube(track, radius=0.014 if a > leg[4] else 1e-4, material=MOVING, name="track"))
    for pk, j, on in zip(pts, which, shown, strict=True):
        mat = palette.Material("plastic", colour_of(pk, HUES[j]))
        x = projected_fibre(pk) if on else _hidden_circle()
        objects.append(curve_tube(x, radius=FIBRE_R if on else HIDDEN / 4, closed=True, material=mat, name="fibre"))
        objects.append(marker(_on_base(pk) if on else BASE_AT, radius=0.06, material=mat, name="base"))
    objects += [curve_tube(projected_fibre(p), radius=MOVING_R, closed=True, material=MOVING, name="moving fibre"),
                marker(_on_base(p), radius=0.08, material=MOVING, name="moving base")]
    labels = [Label(r"$S^2$", at=BASE_AT + (0.0, 0, BASE_R + 0.3)),
              Label(r"$h(q)=R(q)\,\hat{\mathbf{x}}$", at=BASE_AT + (0.0, 0, -BASE_R - 0.3), size=0.8),
              Label(r"$p$", at=_on_base(1.3 * p / 1.01), colour="axis", size=0.85)]
    leg = next(i for i, g in enumerate(LEGS) if a <= g[-1] + 1e-12)
    captions = ("p sweeps a latitude: its fibres fill a torus", "p moves to another latitude",
                "a second torus of fibres, inside the first", "on to a third latitude",
                "nested tori of circles, every pair linked once")
    return Stage(objects=objects, labels=labels, camera=CAMERA, caption=captions[leg])
