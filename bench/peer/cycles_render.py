"""Render a dumped figure step (bench/peer/dump.py) with Blender Cycles on the CPU; write linear RGB.

    .venv-peer/bin/python bench/peer/cycles_render.py SCENE.npz SPP dn|raw OUT.npy [THREADS]

Matches the project's studio: the same meshes and smooth normals, the project's BSDFs mapped onto
Principled (plastic: specular 0.5, roughness = sqrt(GGX alpha); shells: darkened tint, specular 1.0,
alpha = opacity; glass: IOR 1.5; matte: diffuse; metal: metallic), the key soft box as a square area
light of the same radiance, the constant grey world, the vertex-albedo floor, the same camera
(horizontal fov), 12 bounces, OIDN (when `dn`), no adaptive sampling, Standard view (linear output).
Prints one line: CYCLES spp=... render_s=... process_s=...
"""

import json
import sys
import time

T_START = time.perf_counter()

import bpy  # noqa: E402
import mathutils  # noqa: E402
import numpy as np  # noqa: E402


def mesh_object(scene, name, V, F, N=None, C=None):
    me = bpy.data.meshes.new(name)
    me.from_pydata(V.tolist(), [], F.tolist())
    me.update()
    me.polygons.foreach_set("use_smooth", np.ones(len(me.polygons), dtype=bool))
    if N is not None:
        me.normals_split_custom_set_from_vertices(N.tolist())
    if C is not None:
        attr = me.color_attributes.new("col", "FLOAT_COLOR", "POINT")
        attr.data.foreach_set("color", np.concatenate([C, np.ones((len(C), 1), np.float32)], 1).ravel())
    ob = bpy.data.objects.new(name, me)
    scene.collection.objects.link(ob)
    return ob


def principled(info, m):
    mat = bpy.data.materials.new(m["kind"])
    mat.use_nodes = True
    nt = mat.node_tree
    bsdf = nt.nodes["Principled BSDF"]
    alpha = max(m["roughness"], 0.02)
    colour = list(m["colour"])
    inputs = bsdf.inputs
    if m["kind"] == "shell":
        colour = [info["shell_shade"] * c for c in colour]
        inputs["Roughness"].default_value = float(np.sqrt(info["shell_alpha_scale"] * alpha))
        inputs["Specular IOR Level"].default_value = 1.0
    elif m["kind"] == "matte":
        inputs["Roughness"].default_value = 1.0
        inputs["Specular IOR Level"].default_value = 0.0
    elif m["kind"] == "glass":
        inputs["Transmission Weight"].default_value = 1.0
        inputs["IOR"].default_value = 1.5
        inputs["Roughness"].default_value = float(np.sqrt(alpha)) if m["roughness"] > 0 else 0.0
    elif m["kind"] == "metal":
        inputs["Metallic"].default_value = 1.0
        inputs["Roughness"].default_value = float(np.sqrt(alpha))
    else:  # plastic
        inputs["Roughness"].default_value = float(np.sqrt(alpha))
        inputs["Specular IOR Level"].default_value = 0.5
    if m["vertex_colours"]:
        vc = nt.nodes.new("ShaderNodeVertexColor")
        vc.layer_name = "col"
        nt.links.new(vc.outputs["Color"], inputs["Base Color"])
    else:
        inputs["Base Color"].default_value = [*colour, 1.0]
    if m["opacity"] < 1.0:
        inputs["Alpha"].default_value = m["opacity"]
    return mat


def aim(ob, position, target):
    ob.location = position
    ob.rotation_euler = (mathutils.Vector(target) - mathutils.Vector(position)).to_track_quat("-Z", "Y").to_euler()


def main(npz, spp, denoise, out, threads):
    d = np.load(npz)
    info = json.loads(bytes(d["info"]).decode())
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    cy = sc.cycles
    cy.device, cy.samples, cy.use_adaptive_sampling, cy.max_bounces, cy.seed = "CPU", spp, False, 12, 1
    cy.use_denoising = denoise
    if denoise:
        cy.denoiser = "OPENIMAGEDENOISE"
    r = sc.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = info["width"], info["height"], 100
    r.film_transparent = False
    r.threads_mode, r.threads = "FIXED", threads
    r.filter_size = 1.0
    sc.view_settings.view_transform = "Standard"
    for i, m in enumerate(info["shapes"]):
        C = d[f"c{i}"] if f"c{i}" in d else None
        ob = mesh_object(sc, f"s{i}", d[f"v{i}"], d[f"f{i}"], d[f"n{i}"], C)
        ob.data.materials.append(principled(info, m))
    if info["floor"]:
        ob = mesh_object(sc, "floor", d["floor_v"], d["floor_f"], None, np.repeat(d["floor_a"][:, None], 3, 1))
        mat = bpy.data.materials.new("floor")
        mat.use_nodes = True
        nt = mat.node_tree
        nt.nodes.remove(nt.nodes["Principled BSDF"])
        dif, vc = nt.nodes.new("ShaderNodeBsdfDiffuse"), nt.nodes.new("ShaderNodeVertexColor")
        vc.layer_name = "col"
        nt.links.new(vc.outputs["Color"], dif.inputs["Color"])
        nt.links.new(dif.outputs[0], nt.nodes["Material Output"].inputs[0])
        ob.data.materials.append(mat)
    k = info["key"]
    light = bpy.data.lights.new("key", "AREA")
    light.shape, light.size = "SQUARE", k["side"]
    light.energy = k["radiance"] * np.pi * k["side"] ** 2  # one-sided Lambertian emitter: P = L * pi * A
    lo = bpy.data.objects.new("key", light)
    sc.collection.objects.link(lo)
    aim(lo, k["position"], k["target"])
    world = bpy.data.worlds.new("studio")
    sc.world = world
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (info["env_radiance"],) * 3 + (1.0,)
    bg.inputs["Strength"].default_value = 1.0
    cam = bpy.data.cameras.new("camera")
    cam.sensor_fit, cam.angle = "HORIZONTAL", float(np.radians(info["camera"]["fov"]))
    co = bpy.data.objects.new("camera", cam)
    sc.collection.objects.link(co)
    sc.camera = co
    aim(co, info["camera"]["origin"], info["camera"]["target"])
    r.image_settings.file_format, r.image_settings.color_depth = "OPEN_EXR", "32"
    exr = out + ".exr"
    r.filepath = exr
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    render_s = time.perf_counter() - t0
    img = bpy.data.images.load(exr)
    px = np.array(img.pixels[:], dtype=np.float32).reshape(img.size[1], img.size[0], 4)[::-1, :, :3]
    np.save(out, px)
    print(f"CYCLES spp={spp} dn={denoise} render_s={render_s:.2f} process_s={time.perf_counter() - T_START:.2f}")


if __name__ == "__main__":
    if len(sys.argv) < 5:
        raise SystemExit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3] == "dn", sys.argv[4], int(sys.argv[5]) if len(sys.argv) > 5 else 2)
