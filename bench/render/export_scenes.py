#!/usr/bin/env python3
"""probe-render-sphere's default scene around a rig that probe-export wrote (bench/run-export.sh).
Not a test. The geometry is render.h's: sphere radius 1 at (0, 1, 0), Lambert 0.8; ground y = 0,
Lambert 0.18; pinhole camera at (0, 1, 0) + 6 d(0 deg, 15 deg) looking at the centre, +Y up,
vertical fov 30 deg. Only the lights come from the exported rig, included as it is.

  export_scenes.py mitsuba RIG.xml OUT.xml --width W --height H --spp N --max-depth D
      writes a Mitsuba 3 scene that <include>s the rig (render it with `mitsuba`)
  export_scenes.py blender RIG.py OUT.exr --width W --height H --spp N --max-depth D
      run inside Blender (blender -b --factory-startup -P export_scenes.py -- blender ...):
      runs the rig, adds the geometry in Blender's Z-up frame, renders with Cycles
"""
import math
import os
import sys

EL = math.radians(15.0)
CAM = (0.0, 1.0 + 6.0 * math.sin(EL), -6.0 * math.cos(EL))  # ours: +Y up


def options(argv):
    o = {"width": 128, "height": 128, "spp": 64, "max_depth": 5}
    for k in range(0, len(argv), 2):
        o[argv[k].lstrip("-").replace("-", "_")] = int(argv[k + 1])
    return o


def mitsuba(rig, out, o):
    rel = os.path.relpath(os.path.abspath(rig), os.path.dirname(os.path.abspath(out)))
    with open(out, "w") as f:
        f.write(f"""<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="{o['max_depth'] + 1}"/>
        <integer name="rr_depth" value="1048576"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="30"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="{CAM[0]}, {CAM[1]}, {CAM[2]}" target="0, 1, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="{o['spp']}"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="{o['width']}"/>
            <integer name="height" value="{o['height']}"/>
            <rfilter type="box"/>
            <string name="pixel_format" value="rgb"/>
        </film>
    </sensor>
    <shape type="sphere">
        <point name="center" x="0" y="1" z="0"/>
        <float name="radius" value="1"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="100000" y="100000"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.18"/></bsdf>
    </shape>
    <include filename="{rel}"/>
</scene>
""")


def blender(rig, out, o):
    import bpy
    from mathutils import Vector
    # --factory-startup's cube, point light and camera are not part of the scene.
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    exec(compile(open(rig).read(), rig, "exec"), {"__file__": os.path.abspath(rig), "__name__": "rig"})
    scene = bpy.context.scene
    to_b = lambda p: Vector((p[0], -p[2], p[1]))  # Blender (x, y, z) = ours (x, -z, y)

    def diffuse(name, albedo):
        m = bpy.data.materials.new(name)
        m.use_nodes = True
        nodes = m.node_tree.nodes
        nodes.clear()
        bsdf = nodes.new("ShaderNodeBsdfDiffuse")
        bsdf.inputs["Color"].default_value = (albedo, albedo, albedo, 1.0)
        outp = nodes.new("ShaderNodeOutputMaterial")
        m.node_tree.links.new(bsdf.outputs["BSDF"], outp.inputs["Surface"])
        return m

    bpy.ops.mesh.primitive_uv_sphere_add(segments=256, ring_count=128, radius=1.0, location=to_b((0, 1, 0)))
    bpy.ops.object.shade_smooth()
    bpy.context.object.data.materials.append(diffuse("sphere", 0.8))
    bpy.ops.mesh.primitive_plane_add(size=2.0e5, location=(0, 0, 0))
    bpy.context.object.data.materials.append(diffuse("ground", 0.18))
    cam_data = bpy.data.cameras.new("camera")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle_y = math.radians(30.0)
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = to_b(CAM)
    cam.rotation_mode = "QUATERNION"
    cam.rotation_quaternion = (to_b((0, 1, 0)) - cam.location).to_track_quat("-Z", "Y")
    scene.camera = cam
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = o["spp"]
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.max_bounces = o["max_depth"]
    scene.cycles.diffuse_bounces = o["max_depth"]
    scene.cycles.filter_width = 1.0
    scene.render.resolution_x = o["width"]
    scene.render.resolution_y = o["height"]
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = os.path.abspath(out)
    bpy.ops.render.render(write_still=True)


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    kind, rig, out = args[0], args[1], args[2]
    (mitsuba if kind == "mitsuba" else blender)(rig, out, options(args[3:]))
