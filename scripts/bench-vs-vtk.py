#!/usr/bin/python3
"""Compare voltune with VTK 9.1 on one frame, in one run (issue 8).

The frame: Marschner-Lobb 256^3 uint8 (voltune's `ml:256`), 1024x1024,
sample distance 0.5 voxel, Blinn-Phong shading (ambient 0.25, diffuse 0.7,
specular 0.35, shininess 32), trilinear interpolation, camera `orbit:30,20`
(fit to the bounding sphere, 30 degree vertical view angle), voltune's `ml`
transfer function, black background.

VTK renders it off-screen with vtkFixedPointVolumeRayCastMapper (and, with
--gpu-mapper, vtkGPUVolumeRayCastMapper); voltune with `voltune-display
bench`. Timed blocks alternate VTK, voltune, VTK, voltune; each side's figure
is the median over all its timed frames. Both images are scored (PSNR, SSIM,
MS-SSIM) against voltune's high-quality reference of the same view with
`voltune-display compare`. Results: a table on stdout and DIR/bench-vs-vtk.json.
docs/vtk-comparison.md explains how VTK is set up to match.

Run with /usr/bin/python3 (Debian's interpreter, which has python3-vtk9).
"""
import argparse
import datetime
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time

# voltune's `ml` preset (common/transfer_function.cpp): (normalised value, r, g,
# b, alpha); alpha is the opacity of one reference step = 1 voxel of the
# smallest spacing.
ML_PRESET = [
    (0.0, 0.0, 0.0, 0.0, 0.0),
    (0.35, 0.2, 0.4, 1.0, 0.0),
    (0.5, 1.0, 0.9, 0.6, 0.6),
    (0.65, 1.0, 0.3, 0.1, 0.0),
    (1.0, 0.0, 0.0, 0.0, 0.0),
]
# A dense transfer function (issue 14): 40 % of the value range visible
# (0.3-0.7) and opaque enough that most rays end by early termination.
DENSE = [
    (0.0, 0.0, 0.0, 0.0, 0.0),
    (0.3, 0.1, 0.3, 0.9, 0.0),
    (0.35, 0.2, 0.5, 1.0, 0.9),
    (0.5, 0.9, 0.8, 0.5, 0.9),
    (0.65, 1.0, 0.4, 0.1, 0.9),
    (0.7, 1.0, 0.2, 0.1, 0.0),
    (1.0, 0.0, 0.0, 0.0, 0.0),
]
TRANSFER_FUNCTIONS = {"ml": ML_PRESET, "dense": DENSE}
# voltune's defaults (common/render_params.hpp, Lighting).
AMBIENT, DIFFUSE, SPECULAR, SHININESS = 0.25, 0.7, 0.35, 32.0
FOVY_DEG = 30.0  # orbit_camera's default vertical field of view


def log(msg):
    print(msg, flush=True)


def die(msg):
    print("bench-vs-vtk: " + msg, file=sys.stderr, flush=True)
    sys.exit(2)


def run(cmd, **kw):
    """Runs a command, echoing it; dies with its output when it fails."""
    log("  $ " + " ".join(cmd))
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if r.returncode != 0:
        sys.stderr.write(r.stdout)
        die(f"'{cmd[0]} {cmd[1] if len(cmd) > 1 else ''}' failed with exit code {r.returncode}")
    return r.stdout


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--install", action="store_true",
                   help="first run apt-get update && apt-get install -y python3-vtk9 xvfb")
    p.add_argument("--repeat", type=int, default=7,
                   help="timed frames per block, after warm-up (two blocks per renderer; default 7)")
    p.add_argument("--voltune", default="build/display/voltune-display",
                   help="path to voltune-display (default build/display/voltune-display)")
    p.add_argument("--out", default="out/bench-vs-vtk", help="output folder (default out/bench-vs-vtk)")
    p.add_argument("--gpu-mapper", action="store_true",
                   help="also time vtkGPUVolumeRayCastMapper (OpenGL, off-screen; on llvmpipe here)")
    p.add_argument("--bounds", choices=["cell", "point"], default="cell",
                   help="cell (default): VTK's volume padded by one replicated voxel and clipped to "
                        "voltune's cell box; point: VTK's own point box, half a voxel smaller per side")
    # Development knobs; the comparison is defined with their defaults.
    p.add_argument("--tf", default="ml,dense",
                   help="transfer functions to compare on, comma-separated: ml (voltune's preset), dense (40 %% "
                        "of the range visible, most rays end by ERT); default both, each in DIR/NAME/")
    p.add_argument("--volume", default="ml:256", help=argparse.SUPPRESS)
    p.add_argument("--size", type=int, default=1024, help="image width and height (default 1024)")
    p.add_argument("--blocks", type=int, default=2, help=argparse.SUPPRESS)
    p.add_argument("--reference-sample-dist", type=float, default=None,
                   help="sampleDist of voltune's reference (default: voltune's own default)")
    a = p.parse_args()
    if a.repeat < 1:
        die("--repeat must be >= 1")
    if a.blocks < 1:
        die("--blocks must be >= 1")
    return a


def install():
    try:
        import vtkmodules  # noqa: F401  (python3-vtk9 is there: nothing to install twice)
        if shutil.which("Xvfb") or os.environ.get("DISPLAY"):
            log("  (VTK and a display are there: nothing to install)")
            return
    except ImportError:
        pass
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    for cmd in (sudo + ["apt-get", "update"], sudo + ["apt-get", "install", "-y", "python3-vtk9", "xvfb"]):
        log("  $ " + " ".join(cmd))
        if subprocess.run(cmd, env=env).returncode != 0:
            die("'" + " ".join(cmd) + "' failed")


class VirtualDisplay:
    """An Xvfb server for VTK's X11/GLX render window when there is no DISPLAY
    (Debian's VTK 9.1 has neither EGL nor OSMesa windows)."""

    def __init__(self):
        self.proc = None

    def start(self):
        if os.environ.get("DISPLAY"):
            return
        if not shutil.which("Xvfb"):
            die("no DISPLAY and no Xvfb: install xvfb (or run with --install)")
        read_fd, write_fd = os.pipe()
        self.proc = subprocess.Popen(
            ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1280x1280x24", "-nolisten", "tcp", "-noreset"],
            pass_fds=(write_fd,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(write_fd)
        number = b""
        with os.fdopen(read_fd, "rb") as f:
            while not number.endswith(b"\n"):
                chunk = f.read(1)
                if not chunk:
                    break
                number += chunk
        if not number.strip():
            self.stop()
            die("Xvfb did not start")
        os.environ["DISPLAY"] = ":" + number.decode().strip()
        log(f"  (started Xvfb on DISPLAY={os.environ['DISPLAY']}, pid {self.proc.pid})")

    def stop(self):
        if self.proc is not None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
            self.proc = None


# ----------------------------------------------------------------------------
# Geometry: voltune's camera and box (common/camera.cpp, common/volume.hpp).

def orbit_camera(extent, azimuth_deg, elevation_deg, fovy_deg=FOVY_DEG):
    """voltune's orbit_camera for the box centred on the origin: returns eye,
    forward, up (unit) and the bounding-sphere radius."""
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    forward = (-math.cos(el) * math.sin(az), math.cos(el) * math.cos(az), -math.sin(el))
    right = (math.cos(az), math.sin(az), 0.0)
    up = cross(right, forward)
    n = math.sqrt(sum(c * c for c in up))
    up = tuple(c / n for c in up)
    radius = 0.5 * math.sqrt(sum(e * e for e in extent))
    fit = radius / math.sin(math.radians(fovy_deg) * 0.5)
    eye = tuple(-f * fit for f in forward)
    return eye, forward, up, radius, fit


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


# ----------------------------------------------------------------------------
# VTK side.

def load_volume_for_vtk(vtk, raw_path, layout, bounds_mode):
    """The exported voxels as vtkImageData placed where voltune puts them.

    voltune's voxels are cell-centred: voxel i's centre sits at box_min +
    (i + 0.5) * spacing with box_min = -extent / 2, and the box spans the
    whole cells (texture clamped over the outer half voxel). VTK's image data
    is point data whose box ends at the outer voxel centres. "cell" pads one
    replicated voxel on each side (= voltune's clamp-to-edge) and clips the
    rays to voltune's box with six planes; "point" uses VTK's own smaller box.
    Returns the image data and the clipping planes (or None)."""
    import numpy as np
    from vtk.util import numpy_support

    dims = layout["dims"]
    spacing = layout["spacing"]
    dtypes = {"uint8": "u1", "uint16": "u2", "int16": "i2", "float32": "f4"}
    if layout["type"] not in dtypes:
        die(f"{raw_path}: unsupported voxel type {layout['type']}")
    order = ">" if layout.get("endian", "little") == "big" else "<"
    data = np.fromfile(raw_path, dtype=np.dtype(order + dtypes[layout["type"]]))
    if data.size != dims[0] * dims[1] * dims[2]:
        die(f"{raw_path}: {data.size} voxels, the sidecar says {dims}")
    data = data.astype(data.dtype.newbyteorder("="), copy=False).reshape(dims[2], dims[1], dims[0])
    extent = [dims[i] * spacing[i] for i in range(3)]
    box_min = [-0.5 * e for e in extent]
    if bounds_mode == "cell":
        data = np.pad(data, 1, mode="edge")
        origin = [box_min[i] - 0.5 * spacing[i] for i in range(3)]
    else:
        origin = [box_min[i] + 0.5 * spacing[i] for i in range(3)]
    data = np.ascontiguousarray(data)
    image = vtk.vtkImageData()
    image.SetDimensions(data.shape[2], data.shape[1], data.shape[0])
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    array = numpy_support.numpy_to_vtk(data.ravel(order="C"), deep=True)
    array.SetName("scalars")
    image.GetPointData().SetScalars(array)

    planes = None
    if bounds_mode == "cell":
        planes = vtk.vtkPlaneCollection()
        for axis in range(3):
            for sign, where in ((1.0, box_min[axis]), (-1.0, -box_min[axis])):
                plane = vtk.vtkPlane()
                o = [0.0, 0.0, 0.0]
                o[axis] = where
                n = [0.0, 0.0, 0.0]
                n[axis] = sign  # the normal points into the kept half space
                plane.SetOrigin(*o)
                plane.SetNormal(*n)
                planes.AddItem(plane)
    return image, planes, extent


def volume_property(vtk, tf_points, value_range, unit_distance):
    lo, hi = value_range
    colour = vtk.vtkColorTransferFunction()
    colour.SetColorSpaceToRGB()
    opacity = vtk.vtkPiecewiseFunction()
    for v, r, g, b, a in tf_points:
        x = lo + v * (hi - lo)  # voltune's normalised value -> data value
        colour.AddRGBPoint(x, r, g, b)
        opacity.AddPoint(x, a)
    colour.ClampingOn()
    opacity.ClampingOn()
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(unit_distance)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOn()
    prop.SetAmbient(AMBIENT)
    prop.SetDiffuse(DIFFUSE)
    prop.SetSpecular(SPECULAR)
    prop.SetSpecularPower(SHININESS)
    prop.IndependentComponentsOn()
    return prop


class VtkScene:
    """One off-screen render window with one volume, set up once; render()
    draws one frame and returns its time in ms."""

    def __init__(self, vtk, image, planes, prop, extent, size, sample_dist_world, camera_angles, gpu):
        self.vtk = vtk
        self.gpu = gpu
        if gpu:
            mapper = vtk.vtkGPUVolumeRayCastMapper()
            mapper.SetUseJittering(0)
        else:
            mapper = vtk.vtkFixedPointVolumeRayCastMapper()
            mapper.SetImageSampleDistance(1.0)
            mapper.SetMinimumImageSampleDistance(1.0)
            mapper.SetMaximumImageSampleDistance(1.0)
            mapper.SetInteractiveSampleDistance(sample_dist_world)
            mapper.SetIntermixIntersectingGeometry(0)
        mapper.SetInputData(image)
        mapper.SetBlendModeToComposite()
        mapper.SetAutoAdjustSampleDistances(0)
        mapper.SetLockSampleDistanceToInputSpacing(0)
        mapper.SetSampleDistance(sample_dist_world)
        mapper.CroppingOff()
        if planes is not None:
            mapper.SetClippingPlanes(planes)
        self.mapper = mapper

        volume = vtk.vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)

        ren = vtk.vtkRenderer()
        ren.SetBackground(0.0, 0.0, 0.0)
        ren.AddVolume(volume)
        ren.SetTwoSidedLighting(1)
        ren.AutomaticLightCreationOff()
        # voltune: a head light, white, intensity 1 (light and viewer at the eye).
        light = vtk.vtkLight()
        light.SetLightTypeToHeadlight()
        light.SetColor(1.0, 1.0, 1.0)  # diffuse and specular colour
        light.SetAmbientColor(1.0, 1.0, 1.0)  # vtkLight's default is black: no ambient term at all
        light.SetIntensity(1.0)
        ren.AddLight(light)

        eye, forward, up, radius, fit = orbit_camera(extent, *camera_angles)
        cam = vtk.vtkCamera()  # our own: GetActiveCamera() would reset it to VTK's fit
        cam.SetPosition(*eye)
        cam.SetFocalPoint(0.0, 0.0, 0.0)
        cam.SetViewUp(*up)
        cam.SetViewAngle(FOVY_DEG)  # vertical (UseHorizontalViewAngle off)
        cam.SetClippingRange(max(fit - 1.01 * radius, 1e-3 * fit), fit + 1.01 * radius)
        ren.SetActiveCamera(cam)
        self.camera = cam

        win = vtk.vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetMultiSamples(0)
        win.SetSize(size, size)
        win.AddRenderer(ren)
        win.SetDesiredUpdateRate(0.0001)  # a still render, not an interactive one
        self.ren, self.win, self.volume = ren, win, volume

    def render(self):
        start = time.perf_counter()
        self.win.Render()
        self.win.WaitForCompletion()  # GL work Render() queued (texture draw; all of it for the GPU mapper)
        return 1000.0 * (time.perf_counter() - start)

    def save_png(self, path):
        vtk = self.vtk
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(self.win)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        # vtkImageData row 0 is the bottom of the window; vtkPNGWriter writes
        # the top row first, so the PNG is oriented like voltune's (row 0 = top).
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(path)
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()

    def describe(self):
        m = self.mapper
        d = {"mapper": m.GetClassName(), "sample_distance": m.GetSampleDistance(),
             "auto_adjust_sample_distances": m.GetAutoAdjustSampleDistances(),
             "lock_sample_distance_to_input_spacing": m.GetLockSampleDistanceToInputSpacing()}
        if not self.gpu:
            d["image_sample_distance"] = m.GetImageSampleDistance()
            d["threads"] = m.GetNumberOfThreads()
        return d


def read_png_rgb(vtk, path):
    """A PNG as a numpy array [rows from the top, columns, RGB]."""
    from vtk.util import numpy_support
    reader = vtk.vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    img = reader.GetOutput()
    w, h, _ = img.GetDimensions()
    a = numpy_support.vtk_to_numpy(img.GetPointData().GetScalars())
    a = a.reshape(h, w, -1)[::-1, :, :3]  # vtkImageData row 0 = bottom
    return a


def write_png_rgb(vtk, path, rgb):
    import numpy as np
    from vtk.util import numpy_support
    h, w, _ = rgb.shape
    img = vtk.vtkImageData()
    img.SetDimensions(w, h, 1)
    arr = numpy_support.numpy_to_vtk(np.ascontiguousarray(rgb[::-1]).reshape(-1, 3), deep=True)
    img.GetPointData().SetScalars(arr)
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(img)
    writer.Write()


# ----------------------------------------------------------------------------

def main():
    a = parse_args()
    if a.install:
        install()
    try:
        import vtk
    except ImportError:
        die("cannot import vtk: run with /usr/bin/python3 (Debian's python3-vtk9), or pass --install")
    import numpy as np

    voltune = a.voltune
    if not (os.path.isfile(voltune) and os.access(voltune, os.X_OK)):
        die(f"no voltune-display at '{voltune}' (build it, or pass --voltune PATH)")
    names = [t for t in a.tf.split(",") if t]
    for t in names:
        if t not in TRANSFER_FUNCTIONS:
            die(f"--tf: unknown transfer function '{t}' ({', '.join(TRANSFER_FUNCTIONS)})")
    os.makedirs(a.out, exist_ok=True)
    results = {}
    display = VirtualDisplay()  # one X server for every case (VTK keeps its connection)
    try:
        display.start()
        for t in names:
            results[t] = run_case(a, vtk, np, t, os.path.join(a.out, t))
    finally:
        display.stop()
    summary = {"date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
               "ratios_voltune_over_vtk": {t: r["ratio_voltune_over_vtk"] for t, r in results.items()},
               "cases": {t: os.path.join(a.out, t, "bench-vs-vtk.json") for t in results}}
    with open(os.path.join(a.out, "bench-vs-vtk.json"), "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    log("")
    log("| transfer function | VTK ms | voltune frame_ms | voltune / VTK | VTK MS-SSIM | voltune MS-SSIM | ERT rays |")
    log("|---|---|---|---|---|---|---|")
    for t, r in results.items():
        log(f"| {t} | {r['vtk']['median_ms']:.1f} | {r['voltune']['median_frame_ms']:.1f} | "
            f"{r['ratio_voltune_over_vtk']:.3f} | {r['vtk']['mssim']:.4f} | {r['voltune']['mssim']:.4f} | "
            f"{100 * r['voltune']['ert_fraction']:.0f} % |")
    log(f"wrote {os.path.join(a.out, 'bench-vs-vtk.json')}")


def run_case(a, vtk, np, tf_name, out_dir):
    """One transfer function: VTK and voltune alternating, scores, DIR/bench-vs-vtk.json."""
    voltune = a.voltune
    tf_points = TRANSFER_FUNCTIONS[tf_name]
    os.makedirs(out_dir, exist_ok=True)
    out = lambda name: os.path.join(out_dir, name)
    tf_file = out("tf.json")
    with open(tf_file, "w") as f:
        json.dump({"name": tf_name, "points": [list(p) for p in tf_points]}, f)
    # Nothing left over from an earlier run (e.g. one with --gpu-mapper) may pass for this one's.
    for name in ("bench-vs-vtk.json", "vtk.png", "vtk-gpu.png", "voltune.png", "ref.png", "diff-vtk-voltune.png",
                 "compare-vtk.json", "compare-vtk-gpu.json", "compare-voltune.json", "voltune-render.json"):
        if os.path.exists(out(name)):
            os.remove(out(name))
    size = a.size
    camera_spec = "orbit:30,20"
    camera_angles = (30.0, 20.0)
    sample_dist = 0.5
    reps = a.repeat

    scenes = {}
    try:
        log(f"bench-vs-vtk: {a.volume}, {size}x{size}, {camera_spec}, sampleDist {sample_dist}, TF {tf_name}, "
            f"{reps} timed frames x {a.blocks} blocks per renderer")

        # 1. The volume, exactly as voltune sees it.
        raw = out("volume.raw")
        run([voltune, "export-volume", "--volume", a.volume, "--out", raw])
        with open(raw + ".json") as f:
            layout = json.load(f)
        value_range = layout.get("value_range", layout.get("data_range"))
        min_spacing = min(layout["spacing"])

        # 2. VTK scene(s), set up once.
        image, planes, extent = load_volume_for_vtk(vtk, raw, layout, a.bounds)
        prop = volume_property(vtk, tf_points, value_range, unit_distance=1.0 * min_spacing)
        scenes["vtk"] = VtkScene(vtk, image, planes, prop, extent, size, sample_dist * min_spacing,
                                 camera_angles, gpu=False)
        if a.gpu_mapper:
            scenes["vtk-gpu"] = VtkScene(vtk, image, planes, prop, extent, size, sample_dist * min_spacing,
                                         camera_angles, gpu=True)
        for name, scene in scenes.items():
            log(f"  {name}: warm-up (gradients, tables, first frame)")
            scene.render()
            scene.render()
            scene.save_png(out(name + ".png"))

        # 3. Alternating timed blocks: VTK, voltune, VTK, voltune.
        vtk_frames = {name: [] for name in scenes}
        vtk_block_medians = {name: [] for name in scenes}
        vol_time, vol_frame, vol_block_medians = [], [], []
        bench = None
        for block in range(a.blocks):
            for name, scene in scenes.items():
                scene.render()  # one untimed frame after the other renderer ran
                times = [scene.render() for _ in range(reps)]
                vtk_frames[name] += times
                vtk_block_medians[name].append(statistics.median(times))
                log(f"  block {block + 1}: {name} median {statistics.median(times):.1f} ms of {reps}")
            bench_json = out(f"voltune-bench-{block + 1}.json")
            run([voltune, "bench", "--volume", a.volume, "--tf", tf_file, "--width", str(size), "--height", str(size),
                 "--camera", camera_spec, "--sample-dist", str(sample_dist), "--variants", "all",
                 "--repeat", str(reps), "--json", bench_json])
            with open(bench_json) as f:
                bench = json.load(f)
            v = bench["variants"][0]
            if "time_ms_frames" in v:
                vol_time += v["time_ms_frames"]
                vol_frame += v["frame_ms_frames"]
            else:  # an older voltune-display: per-block medians only
                vol_time.append(v["time_ms"])
                vol_frame.append(v["frame_ms"])
            vol_block_medians.append(v["frame_ms"])
            log(f"  block {block + 1}: voltune frame_ms {v['frame_ms']:.1f}, time_ms {v['time_ms']:.1f} "
                f"({v['compiled']})")

        # 4. voltune's image and its reference, then the scores.
        render_cmd = [voltune, "render", "--volume", a.volume, "--tf", tf_file, "--width", str(size), "--height", str(size),
                      "--camera", camera_spec, "--sample-dist", str(sample_dist), "--with-reference",
                      "--reference-out", out("ref.png"), "--out", out("voltune.png"),
                      "--metrics", out("voltune-render.json")]
        if a.reference_sample_dist is not None:
            render_cmd += ["--reference-sample-dist", str(a.reference_sample_dist)]
        run(render_cmd)
        with open(out("voltune-render.json")) as f:
            record = json.load(f)

        quality = {}
        for name in ["voltune"] + list(scenes):
            qjson = out(f"compare-{name}.json")
            run([voltune, "compare", out(name + ".png"), out("ref.png"), "--json", qjson])
            with open(qjson) as f:
                quality[name] = json.load(f)

        # Orientation and alignment check: VTK's image should match voltune's
        # as stored, not flipped; and a difference image to look at.
        vt = read_png_rgb(vtk, out("vtk.png")).astype(np.int16)
        vo = read_png_rgb(vtk, out("voltune.png")).astype(np.int16)
        mad = float(np.mean(np.abs(vt - vo)))
        mad_flipped = float(np.mean(np.abs(vt[::-1] - vo)))
        if mad_flipped < mad:
            log(f"  WARNING: vtk.png matches voltune.png better upside down ({mad_flipped:.2f} vs {mad:.2f})")
        diff = np.clip(np.abs(vt - vo) * 4, 0, 255).astype(np.uint8)
        write_png_rgb(vtk, out("diff-vtk-voltune.png"), diff)
        covered = lambda img: float(np.mean(img.max(axis=2) > 8))

        def psnr(q):
            return q["psnr"] if isinstance(q["psnr"], (int, float)) else float("inf")

        vtk_median = {name: statistics.median(t) for name, t in vtk_frames.items()}
        vol_frame_median = statistics.median(vol_frame)
        vol_time_median = statistics.median(vol_time)
        fp = vtk_median["vtk"]
        result = {
            "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "machine": {"cpu": cpu_name(), "cores": os.cpu_count(), "load_average": list(os.getloadavg()),
                        "platform": platform.platform()},
            "frame": {"volume": a.volume, "width": size, "height": size, "camera": camera_spec,
                      "sample_dist_voxels": sample_dist, "transfer_function": tf_name,
                      "transfer_function_points": [list(p) for p in tf_points],
                      "lighting": {"ambient": AMBIENT, "diffuse": DIFFUSE, "specular": SPECULAR,
                                   "shininess": SHININESS},
                      "vtk_bounds": a.bounds},
            "repeat": reps, "blocks": a.blocks,
            "vtk": {"version": vtk.vtkVersion.GetVTKVersion(), **scenes["vtk"].describe(),
                    "median_ms": fp, "frames_ms": vtk_frames["vtk"],
                    "block_medians_ms": vtk_block_medians["vtk"],
                    "psnr": quality["vtk"]["psnr"], "ssim": quality["vtk"]["ssim"],
                    "mssim": quality["vtk"]["mssim"], "covered": covered(vt)},
            "voltune": {"device": bench["device"], "variant": bench["variants"][0]["compiled"],
                        "median_frame_ms": vol_frame_median, "median_time_ms": vol_time_median,
                        "frame_ms_frames": vol_frame, "time_ms_frames": vol_time,
                        "block_frame_ms_medians": vol_block_medians,
                        "psnr": quality["voltune"]["psnr"], "ssim": quality["voltune"]["ssim"],
                        "mssim": quality["voltune"]["mssim"], "covered": covered(vo),
                        "reference": record.get("reference"),
                        "ert_fraction": record["ert_rays"] / record["rays"] if record.get("rays") else 0.0,
                        "samples": record.get("samples"),
                        "reference_sample_dist": a.reference_sample_dist or 0.5},
            "ratio_voltune_over_vtk": vol_frame_median / fp,
            "ratio_voltune_kernel_over_vtk": vol_time_median / fp,
            "block_ratios_voltune_over_vtk": [v / k for v, k in zip(vol_block_medians, vtk_block_medians["vtk"])],
            "vtk_vs_voltune_mean_abs_diff": mad,
            "images": {"vtk": out("vtk.png"), "voltune": out("voltune.png"), "reference": out("ref.png"),
                       "diff": out("diff-vtk-voltune.png")},
        }
        if "vtk-gpu" in scenes:
            g = vtk_median["vtk-gpu"]
            result["vtk_gpu"] = {**scenes["vtk-gpu"].describe(), "median_ms": g,
                                 "frames_ms": vtk_frames["vtk-gpu"],
                                 "block_medians_ms": vtk_block_medians["vtk-gpu"],
                                 "psnr": quality["vtk-gpu"]["psnr"],
                                 "ssim": quality["vtk-gpu"]["ssim"], "mssim": quality["vtk-gpu"]["mssim"]}
            result["ratio_voltune_over_vtk_gpu"] = vol_frame_median / g
        with open(out("bench-vs-vtk.json"), "w") as f:
            json.dump(result, f, indent=2)
            f.write("\n")

        n_vtk = len(vtk_frames["vtk"])
        log("")
        log(f"# {a.volume}, {size}x{size}, {camera_spec}, sampleDist {sample_dist}, shading, {tf_name} TF; "
            f"medians of {n_vtk} VTK / {len(vol_frame)} voltune frames")
        log(f"# VTK {vtk.vtkVersion.GetVTKVersion()} on {os.cpu_count()} cores ({cpu_name()}); voltune on "
            f"{bench['device']}; quality vs voltune's reference ({os.path.basename(out('ref.png'))})")
        log("")
        log("| renderer | median ms | voltune / this | PSNR dB | SSIM | MS-SSIM |")
        log("|---|---|---|---|---|---|")
        for name, label in (("vtk", "VTK vtkFixedPointVolumeRayCastMapper"),
                            ("vtk-gpu", "VTK vtkGPUVolumeRayCastMapper (llvmpipe GL)")):
            if name in scenes:
                q = quality[name]
                log(f"| {label} | {vtk_median[name]:.1f} | {vol_frame_median / vtk_median[name]:.3f} | "
                    f"{psnr(q):.2f} | {q['ssim']:.4f} | {q['mssim']:.4f} |")
        q = quality["voltune"]
        log(f"| voltune-display ({bench['variants'][0]['compiled']}), frame_ms | {vol_frame_median:.1f} | 1.000 | "
            f"{psnr(q):.2f} | {q['ssim']:.4f} | {q['mssim']:.4f} |")
        log(f"| voltune-display, kernel time_ms | {vol_time_median:.1f} | - | | | |")
        log("")
        log(f"ratio voltune / VTK (frame_ms / Render): {vol_frame_median / fp:.3f}  "
            f"(kernel time_ms / Render: {vol_time_median / fp:.3f})")
        per_block = ", ".join(f"{v:.1f} / {k:.1f} = {v / k:.3f}"
                              for v, k in zip(vol_block_medians, vtk_block_medians["vtk"]))
        log(f"per block, voltune frame_ms / VTK ms: {per_block}")
        spread = [max(m) / min(m) for m in [vol_block_medians] + list(vtk_block_medians.values()) if min(m) > 0]
        if spread and max(spread) > 1.2:
            log(f"WARNING: block medians differ by up to {100 * (max(spread) - 1):.0f} %: the machine was not "
                "quiet; compare the per-block ratios, or rerun")
        log(f"wrote {out('bench-vs-vtk.json')} and vtk.png, voltune.png, ref.png, diff-vtk-voltune.png")
    finally:
        # Close VTK's windows while their X server is still there.
        for scene in scenes.values():
            scene.win.Finalize()
        scenes.clear()
    return result


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


if __name__ == "__main__":
    main()
