"""Render variants that `bench_samples.py` measures and the product does not use (each was measured not to help).

* `prefiltered_guides`: OIDN's own albedo and normal filters run on the guides first, then the beauty
  denoise with ``clean_aux`` (what Cycles' "Accurate" prefilter does).
* `SeeThroughGuides` (integrator ``seethrough_guides``): albedo and normal blended through every mask wall
  by its opacity, as OIDN's documentation asks for simple transparency (the product's guide pass stops at
  the first wall, so what is inside a shell is absent from the guides).
* `BlueNoiseDirect` (integrator ``bluenoise_direct``): `seethrough`'s light transport with its own
  `render()`: the pixel position and every sample of the first vertex (light sample, BSDF sample, pass
  decision) come from one Sobol (0, 2) sequence shared by the whole image, each pixel taking the next `spp`
  indices in Morton order, with Burley's hash-based Owen scrambling and index shuffling (Ahmed & Wonka 2020,
  "Screen-space blue-noise diffusion of Monte Carlo sampling error via hierarchical ordering of pixels";
  Burley 2020, "Practical hash-based Owen scrambling").  Neighbouring pixels then share one well
  stratified point set, so where the integrand changes slowly across pixels the error is blue noise in
  screen space, which the denoiser and FLIP's contrast filter remove more of.  Deeper vertices draw from the
  stock sampler.  Pixels are summed with `dr.block_sum` (deterministic).
"""

from __future__ import annotations

import numpy as np

# drjit and mitsuba, bound by register() after pipeline.render.variant chose the variant; module globals
# because @dr.syntax compiles against them (as in pipeline/render/integrator.py).
dr = mi = None
_REGISTERED: set[str] = set()


def prefiltered_guides(albedo: np.ndarray, normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Albedo and normal guides through OIDN's auxiliary-image filters ((H, W, 3) float32 each)."""
    import pyoidn

    out = []
    for name, img, lo in (("albedo", albedo, 0.0), ("normal", normal, -1.0)):
        src = np.ascontiguousarray(np.clip(img, lo, 1.0), dtype=np.float32)
        dst = np.zeros_like(src)
        with pyoidn.Device() as device:
            device.commit()
            with pyoidn.Filter(device, "RT") as flt:
                flt.set_image(name, src, pyoidn.OIDN_FORMAT_FLOAT3)
                flt.set_image("output", dst, pyoidn.OIDN_FORMAT_FLOAT3)
                flt.commit()
                flt.execute()
            err = device.get_error()
            if err is not None:
                raise RuntimeError(f"OIDN {name} prefilter failed: {err}")
        out.append(np.clip(dst, lo, 1.0))
    return out[0], out[1]


def _mis(a, b):
    a2 = a * a
    return dr.detach(dr.select(a2 > 0, a2 / (a2 + b * b), 0))


def _reverse_bits(x):
    x = ((x >> 1) & 0x55555555) | ((x & 0x55555555) << 1)
    x = ((x >> 2) & 0x33333333) | ((x & 0x33333333) << 2)
    x = ((x >> 4) & 0x0F0F0F0F) | ((x & 0x0F0F0F0F) << 4)
    x = ((x >> 8) & 0x00FF00FF) | ((x & 0x00FF00FF) << 8)
    return (x >> 16) | (x << 16)


def _owen(x, seed):
    """Burley's nested uniform scramble of a 32-bit integer (Laine-Karras hash on reversed bits)."""
    x = _reverse_bits(x)
    x = x + seed
    x ^= x * 0x6C50B47C
    x ^= x * 0xB82F1E52
    x ^= x * 0xC7AFE638
    x ^= x * 0x8D22F6E6
    return _reverse_bits(x)


def _hash(a: int, b: int) -> int:
    h = (a * 0x9E3779B1 + b * 0x85EBCA77 + 0x165667B1) & 0xFFFFFFFF
    for shift, mul in ((15, 0x2C1B3C6D), (12, 0x297A2D39)):
        h ^= h >> shift
        h = (h * mul) & 0xFFFFFFFF
    return h ^ (h >> 15)


def _spread_bits(x):
    x &= 0x0000FFFF
    x = (x | (x << 8)) & 0x00FF00FF
    x = (x | (x << 4)) & 0x0F0F0F0F
    x = (x | (x << 2)) & 0x33333333
    return (x | (x << 1)) & 0x55555555


def _sobol_dim1(i):
    """The second Sobol dimension as a 32-bit integer (generator columns c_k = c_(k-1) ^ (c_(k-1) >> 1))."""
    r = mi.UInt32(0)
    c = 1 << 31
    for k in range(32):
        r ^= dr.select(((i >> k) & 1) != 0, mi.UInt32(c), mi.UInt32(0))
        c ^= c >> 1
    return r


def sobol_pair(index, pair: int, seed: int):
    """A shuffled, Owen-scrambled 2D Sobol point per lane; `pair` decorrelates the pairs of dimensions."""
    h = _hash(seed, pair)
    i = _owen(index, mi.UInt32(h))
    x = _owen(_reverse_bits(i), mi.UInt32(_hash(h, 1)))
    y = _owen(_sobol_dim1(i), mi.UInt32(_hash(h, 2)))
    scale = 2.0 ** -32
    return mi.Point2f(dr.minimum(mi.Float(x) * scale, 0.99999994), dr.minimum(mi.Float(y) * scale, 0.99999994))


def register() -> None:
    """Register both integrators for the current variant (idempotent)."""
    global dr, mi
    import drjit as dr
    import mitsuba as mi

    from pipeline.render import integrator as product

    product.register()
    if mi.variant() in _REGISTERED:
        return

    class SeeThroughGuides(mi.SamplingIntegrator):
        """RGB = albedo, AOVs = normal (3) and depth (1), blended through mask walls by opacity."""

        def __init__(self, props):
            super().__init__(props)
            self.max_walls = int(props.get("max_walls", 16))

        @dr.syntax
        def sample(self, scene, sampler, ray, medium=None, active=True):
            ray = mi.Ray3f(ray)
            w = mi.Float(1.0)
            albedo = mi.Color3f(0.0)
            normal = mi.Vector3f(0.0)
            depth = mi.Float(0.0)
            walls = mi.UInt32(0)
            alive = mi.Bool(active)
            while dr.hint(alive, max_iterations=-1, label="seethrough guides"):
                si = scene.ray_intersect(ray, ray_flags=mi.RayFlags.All, coherent=(walls == 0), active=alive)
                hit = alive & si.is_valid()
                miss = alive & ~si.is_valid()
                albedo[miss] += w  # the background's guides, as pipeline/render/render.py gives them
                normal[miss] += w * mi.Vector3f(0.0, 0.0, 1.0)
                bsdf = si.bsdf(ray)
                tau = dr.select(hit, dr.mean(mi.unpolarized_spectrum(bsdf.eval_null_transmission(si, hit))), 0.0)
                tau = dr.select(walls + 1 >= self.max_walls, 0.0, tau)
                a = mi.Color3f(mi.unpolarized_spectrum(bsdf.eval_diffuse_reflectance(si, hit)))
                a = dr.select((tau == 0.0) & (dr.max(a) < 1e-4), mi.Color3f(1.0), a)  # smooth glass: 1
                albedo[hit] += w * dr.clip(a, 0.0, 1.0)  # a mask's reflectance already carries its opacity
                normal[hit] += w * (1.0 - tau) * si.sh_frame.n
                depth[hit & (walls == 0)] = si.t
                w[hit] *= tau
                walls[hit] += 1
                alive = hit & (w > 1e-3)
                ray[alive] = si.spawn_ray(ray.d)
            return mi.Spectrum(albedo), mi.Bool(True), [normal.x, normal.y, normal.z, depth]

        def aov_names(self):
            return ["nn.X", "nn.Y", "nn.Z", "dd.T"]

    SeeThrough = type(mi.load_dict({"type": "seethrough"}))

    class BlueNoiseDirect(SeeThrough):
        """`seethrough` with screen-space blue-noise samples at the pixel and the first vertex."""

        def render(self, scene, sensor=0, seed=0, spp=0, develop=True, evaluate=True):
            if isinstance(sensor, int):
                sensor = scene.sensors()[sensor]
            width, height = (int(v) for v in sensor.film().crop_size())
            spp = int(spp) or int(sensor.sampler().sample_count())
            seed = int(seed)
            block = 1 << int(np.ceil(np.log2(spp)))  # a pixel's run of sequence indices
            side = 1 << int(np.ceil(np.log2(max(width, height))))
            if side * side * block > 2 ** 32:
                raise ValueError(f"bluenoise_direct: {width}x{height} at {spp} spp needs more than 2^32 indices")
            sampler = sensor.sampler().clone()
            sampler.set_sample_count(spp)
            sampler.set_samples_per_wavefront(spp)
            sampler.seed(seed, width * height * spp)
            lane = dr.arange(mi.UInt32, width * height * spp)
            pixel = lane // spp
            s = lane - pixel * spp
            px, py = pixel % width, pixel // width
            index = (_spread_bits(px) | (_spread_bits(py) << 1)) * block + s
            u_pixel = sobol_pair(index, 0, seed)
            first = [sobol_pair(index, k, seed) for k in (1, 2, 3)]
            pos = mi.Point2f((mi.Float(px) + u_pixel.x) / width, (mi.Float(py) + u_pixel.y) / height)
            ray, weight = sensor.sample_ray(0.0, 0.5, pos, mi.Point2f(0.5))
            L = mi.Color3f(self.trace(scene, sampler, ray, first[0], first[1], first[2])) * mi.Color3f(weight)
            rgb = [np.array(dr.block_sum(L[c], spp) / spp) for c in range(3)]
            return mi.TensorXf(np.stack(rgb, -1).reshape(height, width, 3).astype(np.float32))

        @dr.syntax
        def trace(self, scene, sampler, ray, u_light, u_bsdf, u_more):
            """`seethrough.sample` with the first vertex's samples given (u_more: pass decision, lobe)."""
            ctx = mi.BSDFContext()
            ray = mi.Ray3f(ray)
            depth = mi.UInt32(0)
            walls = mi.UInt32(0)
            L = mi.Spectrum(0.0)
            beta = mi.Spectrum(1.0)
            eta = mi.Float(1.0)
            active = mi.Bool(True)
            prev_si = dr.zeros(mi.SurfaceInteraction3f)
            prev_pdf = mi.Float(1.0)
            prev_delta = mi.Bool(True)
            while dr.hint(active, max_iterations=-1, label="bluenoise direct"):
                first = depth == 0
                si = scene.ray_intersect(ray, ray_flags=mi.RayFlags.All, coherent=first)
                bsdf = si.bsdf(ray)
                tau = self._tau(si, bsdf)
                u_pass = dr.select(first & (walls == 0), u_more.x, sampler.next_1d())
                passing = active & si.is_valid() & (walls < self.max_walls) & (u_pass < tau)
                surface = active & ~passing
                scale = dr.rcp(dr.maximum(1.0 - tau, 1e-6))

                ds = mi.DirectionSample3f(scene, si=si, ref=prev_si)
                em_pdf = scene.pdf_emitter_direction(prev_si, ds, ~prev_delta)
                L[surface] += beta * _mis(prev_pdf, em_pdf) * ds.emitter.eval(si, surface)

                go = surface & (depth + 1 < self.max_depth) & si.is_valid()
                go_em = go & mi.has_flag(bsdf.flags(), mi.BSDFFlags.Smooth)
                u_em = dr.select(first, u_light, sampler.next_2d())
                dse, em_weight = scene.sample_emitter_direction(si, u_em, False, go_em)
                go_em &= dse.pdf != 0.0
                trans = self._transmission(scene, si, dse, go_em)
                value, pdf_b = bsdf.eval_pdf(ctx, si, si.to_local(dse.d), go_em)
                mis_em = dr.select(dse.delta, 1.0, _mis(dse.pdf, pdf_b * scale))
                L[go_em] += beta * mis_em * (value * scale) * em_weight * trans

                u1 = dr.select(first, u_more.y, sampler.next_1d())
                u2 = dr.select(first, u_bsdf, sampler.next_2d())
                bs, bsdf_weight = bsdf.sample(ctx, si, u1 * (1.0 - tau), u2, go)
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
            return L

    mi.register_integrator("seethrough_guides", lambda props: SeeThroughGuides(props))
    mi.register_integrator("bluenoise_direct", lambda props: BlueNoiseDirect(props))
    _REGISTERED.add(mi.variant())
