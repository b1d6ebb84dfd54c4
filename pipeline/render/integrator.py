"""`seethrough`: a path tracer for stages with see-through (mask) surfaces, ~1.7x faster than `volpath`.

Why not the stock integrators (docs/design.md §5):

* `path` treats a mask as opaque for shadow rays: a glass shell casts a black, noisy shadow and what
  is inside it gets no direct key light.
* `volpath` gets that right, but on the shell figures it costs 1.6-2.2x `path`. The paths bounce
  between the see-through walls, and its general medium and null-interface machinery runs at every
  crossing.

What `seethrough` does differently, at each hit of a mask wall with null transmission τ = 1 − opacity:

* **Pass.** With probability τ the path passes straight through, with weight 1. This is not a path
  vertex: no light sample is taken, and it does not count towards `max_depth`; what the surface emits
  is still collected (the studio's key light is a null-BSDF rectangle, τ = 1, that hides no sky). At most `max_walls`
  crossings are allowed per path, 16 by default.  The passes run in a small loop of their own
  (``pass_loop``, default true), so the surface body runs once a vertex and not once a wall; a pass
  draws the sample dimensions a surface iteration would, and the image is bit for bit the same as
  with one iteration a wall (``pass_loop`` false; tests/render/test_integrator.py).
* **Surface event.** Otherwise the vertex is a surface event of the mask's nested BSDF: the mask's
  eval and pdf are divided by its opacity, and its sample is drawn from the nested BSDF.
* **Shadow rays** pass every wall and multiply its τ into their transmission (up to `max_walls`); an
  opaque surface ends them.

Everything else is `path`: next-event estimation with MIS (power heuristic), Russian roulette from
`rr_depth`, and `max_depth`. It is unbiased for the same light transport as `volpath` with masks and no
media: tests/render/test_integrator.py checks a white furnace and the mean of a shell scene against
`volpath`.

Two options the stock scenes leave off (`bench/bench_samples.py` measures them; README, Time to a clean
slide, says why they stay off):

* ``sky_probes`` (default 0): k more BSDF samples at a path's first surface whose rays only ask whether
  they reach the sky (through the walls).  Each adds 1/(k+1) of the sky's light along it, and the path's
  own BSDF sample, when it reaches the sky next, counts 1/(k+1): the same expected value, with k+1
  samples of the ambient occlusion around objects on the floor.
* ``walls`` (default true): false for a scene without masks, where shadow and probe rays are one
  `ray_test` each and no null transmission is evaluated (about `path`'s cost: 0.42 s against 0.40 s on the
  tubes at 480×270 and 16 spp, timed by hand).
"""

from __future__ import annotations

_REGISTERED: set[str] = set()  # variants this integrator is registered for
# drjit and mitsuba, bound by register(): importing them at module import would load libLLVM before
# pipeline.render.variant chose it.  Module globals (not closure variables), because @dr.syntax
# recompiles `sample` against the module's globals.
dr = mi = None


def _mis(a, b):
    a2 = a * a
    return dr.detach(dr.select(a2 > 0, a2 / (a2 + b * b), 0))


def register() -> None:
    """Register `seethrough` with Mitsuba for the current variant (idempotent)."""
    global dr, mi
    import drjit as dr
    import mitsuba as mi

    variant = mi.variant()
    if variant in _REGISTERED:
        return

    class SeeThrough(mi.SamplingIntegrator):
        def __init__(self, props):
            super().__init__(props)
            self.max_depth = int(props.get("max_depth", 12))
            self.rr_depth = int(props.get("rr_depth", 5))
            self.max_walls = int(props.get("max_walls", 16))
            self.sky_probes = int(props.get("sky_probes", 0))
            self.walls = bool(props.get("walls", True))  # False: no mask in the scene, plain shadow rays
            self.pass_loop = bool(props.get("pass_loop", True))
            if props.get("hide_emitters", False):
                raise ValueError("seethrough: hide_emitters is not supported (the studio shows its emitters)")
            if self.max_depth < 1 or self.rr_depth < 1 or self.max_walls < 0 or self.sky_probes < 0:
                raise ValueError("seethrough: max_depth and rr_depth must be >= 1, max_walls and sky_probes >= 0, "
                                 f"got {self.max_depth}, {self.rr_depth}, {self.max_walls}, {self.sky_probes}")

        def _tau(self, si, bsdf):
            """Null transmission of the surface at si (0 for an opaque one; always 0 without walls)."""
            if not self.walls:
                return mi.Float(0.0)
            return dr.select(si.is_valid(), dr.mean(mi.unpolarized_spectrum(bsdf.eval_null_transmission(si))), 0.0)

        def _shadow(self, scene, si, ds, active):
            """Transmission from si to the light sample ds: through the walls, or one shadow ray without any."""
            if self.walls:
                return self._transmission(scene, si, ds, active)
            return dr.select(scene.ray_test(si.spawn_ray_to(ds.p), active), 0.0, 1.0)

        def _sky(self, scene, si, d, active):
            """Transmission from si along d to the sky (0 if something opaque, an emitter included, is in the
            way): through the walls, or one ray without any."""
            if self.walls:
                return self._through_walls(scene, si.spawn_ray(d), active)
            return dr.select(scene.ray_test(si.spawn_ray(d), active), 0.0, 1.0)

        def _transmission(self, scene, si, ds, active):
            """Product of the null transmissions of the walls between si and the light sample ds."""
            return self._through_walls(scene, si.spawn_ray_to(ds.p), active)

        @dr.syntax
        def _through_walls(self, scene, ray, active):
            """Product of the null transmissions of the walls along `ray` up to its maxt (an opaque surface
            gives 0; so do more than `max_walls` walls)."""
            trans = mi.Float(1.0)
            crossed = mi.UInt32(0)
            alive = mi.Bool(active)
            while dr.hint(alive, max_iterations=-1, label="seethrough shadow"):
                hit_si = scene.ray_intersect(ray, ray_flags=mi.RayFlags.All, coherent=False, active=alive)
                hit = alive & hit_si.is_valid()
                tau = dr.mean(mi.unpolarized_spectrum(hit_si.bsdf(ray).eval_null_transmission(hit_si, hit)))
                trans[hit] *= tau
                crossed[hit] += 1
                alive = hit & (trans > 0) & (crossed <= self.max_walls)
                rest = ray.maxt - hit_si.t
                onward = hit_si.spawn_ray(ray.d)
                onward.maxt = rest * (1.0 - mi.math.ShadowEpsilon)
                ray[alive] = onward
            return dr.select(crossed <= self.max_walls, trans, 0.0)

        def _emission(self, scene, si, prev_si, prev_pdf, prev_delta, depth, active):
            """Radiance emitted towards the path at si, MIS-weighted against the light sample taken at
            prev_si.  The sky seen from the first surface is averaged with that vertex's sky probes."""
            ds = mi.DirectionSample3f(scene, si=si, ref=prev_si)
            em_pdf = scene.pdf_emitter_direction(prev_si, ds, active & ~prev_delta)
            sky_share = dr.select(~si.is_valid() & (depth == 1), 1.0 / (1 + self.sky_probes), 1.0)
            return sky_share * _mis(prev_pdf, em_pdf) * ds.emitter.eval(si, active)

        @dr.syntax
        def sample(self, scene, sampler, ray, medium=None, active=True):
            ctx = mi.BSDFContext()
            ray = mi.Ray3f(ray)
            depth = mi.UInt32(0)
            walls = mi.UInt32(0)
            L = mi.Spectrum(0.0)
            beta = mi.Spectrum(1.0)
            eta = mi.Float(1.0)
            active = mi.Bool(active)
            prev_si = dr.zeros(mi.SurfaceInteraction3f)
            prev_pdf = mi.Float(1.0)
            prev_delta = mi.Bool(True)
            env = scene.environment() if self.sky_probes > 0 else None

            while dr.hint(active, max_iterations=-1, label="seethrough"):
                si = scene.ray_intersect(ray, ray_flags=mi.RayFlags.All, coherent=(depth == 0))
                # Emission where the path arrives, a wall it will pass included (the studio's key light is
                # one: a null BSDF, so it does not hide the sky; MIS against the last vertex's light sample).
                L[active] += beta * self._emission(scene, si, prev_si, prev_pdf, prev_delta, depth, active)
                bsdf = si.bsdf(ray)
                tau = self._tau(si, bsdf)
                passing = active & si.is_valid() & (walls < self.max_walls) & (sampler.next_1d() < tau)
                if self.pass_loop:
                    # Pass the walls in a small loop of their own: the surface body below runs once per
                    # path vertex, not once per wall.  A pass draws the dimensions a surface iteration would
                    # (light, BSDF, probes, roulette), so every lane's sample sequence, and
                    # so the image, is the same as with one iteration per wall.
                    while dr.hint(passing, max_iterations=-1, label="seethrough walls"):
                        sampler.next_2d(passing)  # light
                        sampler.next_1d(passing)  # BSDF
                        sampler.next_2d(passing)
                        for _ in range(self.sky_probes):
                            sampler.next_1d(passing)
                            sampler.next_2d(passing)
                        sampler.next_1d(passing)  # roulette
                        ray[passing] = si.spawn_ray(ray.d)
                        walls[passing] += 1
                        si[passing] = scene.ray_intersect(ray, ray_flags=mi.RayFlags.All, coherent=(depth == 0),
                                                          active=passing)
                        L[passing] += beta * self._emission(scene, si, prev_si, prev_pdf, prev_delta, depth, passing)
                        bsdf[passing] = si.bsdf(ray)
                        tau[passing] = self._tau(si, bsdf)
                        passing &= si.is_valid() & (walls < self.max_walls) & (sampler.next_1d(passing) < tau)
                surface = active & ~passing
                scale = dr.rcp(dr.maximum(1.0 - tau, 1e-6))  # surface event: the nested BSDF

                go = surface & (depth + 1 < self.max_depth) & si.is_valid()

                # Light sample: shadow ray through the walls.
                go_em = go & mi.has_flag(bsdf.flags(), mi.BSDFFlags.Smooth)
                dse, em_weight = scene.sample_emitter_direction(si, sampler.next_2d(), False, go_em)
                go_em &= dse.pdf != 0.0
                trans = self._shadow(scene, si, dse, go_em)
                value, pdf_b = bsdf.eval_pdf(ctx, si, si.to_local(dse.d), go_em)
                mis_em = dr.select(dse.delta, 1.0, _mis(dse.pdf, pdf_b * scale))
                L[go_em] += beta * mis_em * (value * scale) * em_weight * trans

                # BSDF sample.  A mask samples its nested BSDF when u < opacity: u in [0, 1 - tau)
                # gives weight = the nested weight and pdf = opacity x the nested pdf.
                bs, bsdf_weight = bsdf.sample(ctx, si, sampler.next_1d() * (1.0 - tau), sampler.next_2d(), go)
                # Sky probes at the first surface: more BSDF samples whose rays only ask whether they reach
                # the sky (through the walls).  Each adds its share of the sky's light, and the path's own
                # sample above counts for 1 / (1 + sky_probes) of it: the same expected value, and the
                # ambient occlusion around every object on the floor, most of the noise, has 1 + k samples.
                probe = go & (depth == 0) & (env is not None)
                for _ in range(self.sky_probes):
                    bs_k, weight_k = bsdf.sample(ctx, si, sampler.next_1d() * (1.0 - tau), sampler.next_2d(), probe)
                    reach = probe & (bs_k.pdf > 0.0)
                    wo_k = si.to_world(bs_k.wo)
                    t_k = self._sky(scene, si, wo_k, reach)
                    sky_si = dr.zeros(mi.SurfaceInteraction3f)  # a miss: the sky along wo_k
                    sky_si.t = dr.inf
                    sky_si.wi = -wo_k
                    ds_k = mi.DirectionSample3f(scene, si=sky_si, ref=si)
                    # MIS against the sky's own light samples, as for the path's sample (none in the studio)
                    em_pdf_k = scene.pdf_emitter_direction(
                        si, ds_k, reach & ~mi.has_flag(bs_k.sampled_type, mi.BSDFFlags.Delta))
                    mis_k = _mis(bs_k.pdf * scale, em_pdf_k)
                    sky = env.eval(sky_si, reach) if env is not None else mi.Spectrum(0.0)
                    L[reach] += beta * weight_k * t_k * mis_k * sky / (1 + self.sky_probes)
                beta[go] *= bsdf_weight
                eta[go] *= bs.eta
                prev_si[surface] = dr.detach(si, True)
                prev_pdf[surface] = bs.pdf * scale
                prev_delta[surface] = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Delta)
                ray[go] = si.spawn_ray(si.to_world(bs.wo))
                ray[passing] = si.spawn_ray(ray.d)
                walls[passing] += 1
                depth[surface] += 1

                beta_max = dr.max(mi.unpolarized_spectrum(beta))
                rr_prob = dr.minimum(beta_max * eta * eta, 0.95)
                rr = go & (depth >= self.rr_depth)
                beta[rr] *= dr.rcp(rr_prob)
                survive = ~rr | (sampler.next_1d() < rr_prob)
                active = passing | (go & survive & (beta_max != 0))
            return L, depth != 0, []

        def aov_names(self):
            return []

        def to_string(self):
            return (f"SeeThrough[max_depth={self.max_depth}, rr_depth={self.rr_depth}, max_walls={self.max_walls}, "
                    f"sky_probes={self.sky_probes}, walls={self.walls}]")

    mi.register_integrator("seethrough", lambda props: SeeThrough(props))
    _REGISTERED.add(variant)
