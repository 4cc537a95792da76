# SPDX-License-Identifier: BSD-3-Clause
"""The layerscan command line: demo, eval, and the tools around them."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from . import _core
from .io import DEPTH_FORMATS

# The camera pose without --height/--pitch/--roll, --floor auto or a config file's camera section.
DEFAULT_POSE = {"height": 0.6, "pitch": 0.0, "roll": 0.0}


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ValueError(message)


def _preset_config(preset=None):
    """The --preset's config; the defaults without one."""
    return _core.ExtractorConfig.preset(preset) if preset else _core.ExtractorConfig()


def _config(path, preset=None):
    """(ExtractorConfig, camera section or None): the --preset's config (the defaults without
    one) with the --config file's fields on top."""
    base = _preset_config(preset)
    if not path:
        return base, None
    from .config_file import load_config

    return load_config(path, base)


def _pose_of(args, camera) -> dict:
    """The pose the flags ask for: {"floor_frames": N} for --floor auto, else height, pitch and
    roll from explicit --height/--pitch/--roll, then the config file's camera section, then the
    defaults."""
    given = {
        k: getattr(args, k) for k in ("height", "pitch", "roll") if getattr(args, k) is not None
    }
    if getattr(args, "floor", None) == "auto":
        if given:
            raise ValueError("--floor auto finds height, pitch and roll: give it or them, not both")
        if args.floor_frames < 1:
            raise ValueError(f"--floor-frames: must be at least 1, got {args.floor_frames}")
        return {"floor_frames": args.floor_frames}
    return {**DEFAULT_POSE, **(camera or {}), **given}


def _pose_args(args, camera) -> dict:
    """Keyword arguments of the grabber (and of a file stream) for the pose."""
    pose = _pose_of(args, camera)
    if "floor_frames" in pose:
        return pose
    return {"T_base_camera": _core.camera_pose(pose["height"], pose["pitch"], pose["roll"])}


def _print_floor(floor) -> None:
    print(
        f"floor: height {floor.height:.3f} m, pitch {floor.pitch:.4f} rad "
        f"({math.degrees(floor.pitch):.2f} deg), roll {floor.roll:.4f} rad "
        f"({math.degrees(floor.roll):.2f} deg), {100 * floor.inlier_ratio:.0f}% of the points on it"
    )


class _GrabberStream:
    """The OpenNI2 grabber over a device or an .oni recording."""

    def __init__(self, source, config, pose, args):
        self.source, self.config, self.pose, self.args = source, config, pose, args
        self.grabber = None

    def __enter__(self):
        a = self.args
        self.grabber = _core.OpenNI2Grabber(
            self.source,
            config=self.config,
            **self.pose,
            realtime=getattr(a, "realtime", False),
            repeat=getattr(a, "repeat", False),
            record=getattr(a, "record", None),
        ).__enter__()
        return self

    def __exit__(self, *exc):
        return self.grabber.__exit__(*exc)

    def header(self) -> str:
        g, k = self.grabber, self.grabber.intrinsics
        return (
            f"source: {self.source or 'first OpenNI2 device'} ({g.width}x{g.height} @ "
            f"{g.fps:g} Hz, fx {k.fx:.1f} fy {k.fy:.1f}"
            + (f", {g.frame_count} frames)" if g.is_file else ")")
        )

    @property
    def count(self):
        g = self.grabber
        return g.frame_count if g.is_file and not getattr(self.args, "repeat", False) else None

    @property
    def floor(self):
        return self.grabber.floor

    @property
    def scan_time(self) -> float:
        return 1.0 / self.grabber.fps if self.grabber.fps > 0 else 0.0

    def frames(self):
        from .runner import grabber_frames

        return grabber_frames(self.grabber)

    def footer(self) -> str:
        return f", {self.grabber.dropped} dropped"


class _FileStream:
    """A sources.Source (bag, .pcd, images, CARMEN log) described by an Extractor."""

    def __init__(self, open_source, config, pose):
        self.open_source, self.config, self.pose = open_source, config, pose
        self.source = self.describer = None

    def __enter__(self):
        from .runner import SourceDescriber

        self.source = self.open_source()
        try:
            if self.source.kind == "scan" and self.config is None:
                import warnings

                warnings.warn(
                    "laser scans with the kinect config: pass --preset (sick_lms, "
                    "hokuyo_urg, hokuyo_utm) for the laser's noise and limits",
                    UserWarning,
                    stacklevel=1,
                )
            self.describer = SourceDescriber(
                self.source,
                self.config or _core.ExtractorConfig(),
                self.pose.get("T_base_camera"),
                self.pose.get("floor_frames", 0),
            )
        except BaseException:
            self.source.close()
            raise
        return self

    def __exit__(self, *exc):
        self.source.close()
        return False

    def header(self) -> str:
        n = f", {self.source.count} frames" if self.source.count else ""
        return f"source: {self.source.name} ({self.source.kind}{n})"

    @property
    def count(self):
        return self.source.count

    @property
    def floor(self):
        return self.describer.floor

    scan_time = 0.0

    def frames(self):
        return iter(self.describer)

    def footer(self) -> str:
        return ""


def json_line(frame, timing: bool = False) -> str:
    """One frame's JSON line: index, timestamp and the description, without the timings unless
    timing (they differ run to run; without them two runs of one input give the same bytes)."""
    record = {"index": frame.index, "timestamp": frame.timestamp, **frame.description.to_dict()}
    if not timing:
        del record["timing_ms"]
    return json.dumps(record) + "\n"


def _progress(count):
    """A tqdm bar (frames, frames/s) on stderr when it is a terminal; None without tqdm."""
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    return tqdm(
        total=count, unit="frame", file=sys.stderr, disable=None, leave=False, dynamic_ncols=True
    )


def _play(stream, args, picture=None, scene=None, title=None, inputs=()) -> int:
    """Runs a stream, printing a line per frame and the last frame's table, writing JSON lines
    (--json) and a ROS 2 bag (--bag-out) as it goes: Ctrl-C leaves whole lines and a closed bag."""
    from .report import landmark_table

    from .outputs import atomic_path, check_output

    _require(args.frames >= 0, f"--frames: must be >= 0 (0 = all), got {args.frames}")
    inputs = [*inputs, getattr(args, "record", None)]
    if picture:
        check_output(picture, inputs, "--picture")
    if getattr(args, "picture_3d", None):
        check_output(args.picture_3d, inputs, "--picture-3d")
    json_path, bag_path = getattr(args, "json", None), getattr(args, "bag_out", None)
    if json_path:  # JSON lines go straight to the file: Ctrl-C keeps whole lines
        check_output(json_path, inputs, "--json")
    if bag_path:
        from .bag_writer import check_bag_output

        check_bag_output(bag_path)
    last, n, t0 = None, 0, time.perf_counter()
    out = bag = bar = view = None
    try:
        with stream:
            print(stream.header())
            out = open(json_path, "w") if json_path else None
            if bag_path:
                from .bag_writer import BagWriter

                bag = BagWriter(bag_path, frame_id=args.frame_id, scan_time=stream.scan_time)
            total = (
                stream.count if not args.frames else min(args.frames, stream.count or args.frames)
            )
            bar = _progress(total)
            if getattr(args, "rerun", False) or getattr(args, "rerun_save", None):
                from .rerun_view import RerunView

                view = RerunView(spawn=True, save=getattr(args, "rerun_save", None))
            say = bar.write if bar is not None else print
            for frame in stream.frames():
                if n == 0 and stream.floor is not None:
                    _print_floor(stream.floor)
                n += 1
                last = frame
                d = frame.description
                counts = [
                    sum(len(getattr(l, a)) for l in d.layers)
                    for a in ("lines", "curves", "corners")
                ]
                say(
                    f"frame {frame.index:5d}  t={frame.timestamp:8.3f} s  lines {counts[0]:3d}  "
                    f"curves {counts[1]:3d}  corners {counts[2]:3d}  {d.timing_ms['total']:6.2f} ms"
                )
                if out:
                    out.write(json_line(frame, getattr(args, "timing", False)))
                if bag:
                    bag.write(d, frame.stamp_ns)
                if view is not None:
                    view.log(frame)
                if bar is not None:
                    bar.update()
                if args.frames and n >= args.frames:
                    break
            footer = stream.footer()
    finally:
        if bar is not None:
            bar.close()
        if out:
            out.close()
        if bag:
            bag.close()
        if view is not None:
            view.close()
    elapsed = time.perf_counter() - t0
    if last is None:
        print("no frame was captured")
        return 1
    print(f"\n{n} frames in {elapsed:.2f} s ({n / elapsed:.1f} frames/s){footer}")
    if bag:
        print(f"ROS 2 bag written to {bag_path} ({bag.frames} frames)")
    print(f"landmarks of frame {last.index}:")
    print(landmark_table(last.description))
    if picture:
        from .plotting import plot_description, plot_layers

        with atomic_path(picture, inputs, "--picture") as tmp:
            if scene is not None:  # the demo: the paper's Fig. 6 layout beside the scene
                plot_description(last.description, tmp, scene=scene, title=title)
            else:
                plot_layers(last.description, tmp, title=f"frame {last.index}")
        print(f"picture written to {picture}")
    picture_3d = getattr(args, "picture_3d", None)
    if picture_3d:
        from .plotting import plot_layers_3d

        with atomic_path(picture_3d, inputs, "--picture-3d") as tmp:
            plot_layers_3d(
                last.description, tmp, title=f"frame {last.index}: the layers at their heights"
            )
        print(f"3-D picture written to {picture_3d}")
    return 0


def _bundled_recording() -> str:
    from importlib import resources

    return str(resources.files("layerscan") / "data" / "recordings" / "paper_room.oni")


def _cmd_demo(args) -> int:
    from . import sim

    spec = sim.load_scene("paper_room")
    print(f"scene '{spec.name}': {spec.description}")
    print("playing the bundled Kinect-like recording through the OpenNI2 grabber\n")
    T = _core.camera_pose(spec.camera_height, spec.camera_pitch, spec.camera_roll)
    args.frame_id, args.bag_out = "base_link", None
    stream = _GrabberStream(
        _bundled_recording(), _core.ExtractorConfig(), {"T_base_camera": T}, args
    )
    return _play(
        stream,
        args,
        picture=args.output,
        inputs=[_bundled_recording()],
        scene=spec.scene,
        title="layerscan demo: the bundled paper-like scene",
    )


def _is_grabber_source(source: str) -> bool:
    """'kinect', a device URI or an .oni recording: the OpenNI2 grabber's sources."""
    return (
        source == "kinect"
        or source.lower().endswith(".oni")
        or ("://" in source and not Path(source).exists())
    )


def _intrinsics_args(args):
    """Intrinsics from --fx --fy --cx --cy: None when none is given (camera_info or the
    defaults decide), the C++ defaults for those left out."""
    given = {k: getattr(args, k, None) for k in ("fx", "fy", "cx", "cy")}
    if all(v is None for v in given.values()):
        return None
    lens = _core.Intrinsics()
    v = {k: (getattr(lens, k) if x is None else x) for k, x in given.items()}
    for k in ("fx", "fy"):
        _require(v[k] > 0 and math.isfinite(v[k]), f"--{k}: must be a positive number, got {v[k]}")
    return _core.Intrinsics(v["fx"], v["fy"], v["cx"], v["cy"])


def _run_config(args):
    """(config, camera section) of run-like commands: --preset, then --config, then --layers."""
    config, camera = _config(args.config, args.preset)
    if getattr(args, "layers", None):
        try:
            heights = [float(h) for h in args.layers.split(",")]
        except ValueError:
            raise ValueError(
                f"--layers: expected heights in metres like 0.1,0.3,0.5, got '{args.layers}'"
            ) from None
        config.layer_heights = heights
        try:
            config.validate()
        except ValueError as e:
            raise ValueError(f"--layers: {e}") from None
    return config, camera


def _cmd_run(args) -> int:
    config, camera = _run_config(args)
    pose = _pose_args(args, camera)
    if _is_grabber_source(args.source):
        source = None if args.source == "kinect" else args.source
        return _play(
            _GrabberStream(source, config, pose, args),
            args,
            picture=args.picture,
            inputs=[args.source],
        )
    from .sources import open_source

    k = _intrinsics_args(args)

    def opened():
        return open_source(
            args.source,
            topic=args.topic,
            intrinsics=k,
            scale=args.scale,
            depth_format=args.depth_format,
            fps=args.fps,
        )

    # No --preset and no --config: None tells the stream to warn if the source is a laser.
    default = args.preset is None and args.config is None and not args.layers
    return _play(
        _FileStream(opened, None if default else config, pose),
        args,
        picture=args.picture,
        inputs=[args.source],
    )


def _floor_of_source(args):
    """The FloorEstimate of a calibrate source: a recording or device through the grabber, else
    the first --frames frames of any source 'run' reads with depth images or clouds."""
    src = args.source
    _require(args.frames >= 1, f"--frames: must be at least 1, got {args.frames}")
    if _is_grabber_source(src):
        with _core.OpenNI2Grabber(None if src == "kinect" else src, floor_frames=args.frames) as g:
            for _ in g:
                return g.floor
        raise ValueError(f"{src}: no frame was captured")
    from itertools import islice

    from .runner import floor_of_frames
    from .sources import open_source

    with open_source(
        src,
        topic=args.topic,
        intrinsics=_intrinsics_args(args),
        scale=args.scale,
        depth_format=args.depth_format,
    ) as source:
        if source.kind == "scan":
            raise ValueError(
                f"{src}: laser scans lie in the sensor's plane and need no camera pose; "
                "calibrate looks for the floor in depth images or point clouds"
            )
        frames = list(islice(source, args.frames))
    _require(bool(frames), f"{src}: no frame to look for the floor in")
    return floor_of_frames(frames)


def _cmd_calibrate(args) -> int:
    from .config_file import camera_snippet
    from .outputs import atomic_output, check_output

    if args.output:
        check_output(args.output, [args.source], "--output")
    floor = _floor_of_source(args)
    _print_floor(floor)
    yaml = bool(args.output) and args.output.lower().endswith((".yaml", ".yml"))
    snippet = camera_snippet(floor.height, floor.pitch, floor.roll, yaml=yaml)
    if args.output:
        with atomic_output(args.output, [args.source], "--output") as f:
            f.write(snippet)
        print(f"pose written to {args.output} (pass it to 'layerscan run --config')")
    else:
        print(snippet, end="")
    return 0


def _cmd_simulate(args) -> int:
    from . import sim
    from .oni import OniWriter, fov_of
    from .outputs import atomic_path, check_output

    _require(args.frames >= 1, f"--frames: must be at least 1, got {args.frames}")
    _require(args.fps >= 1, f"--fps: must be at least 1, got {args.fps}")
    _require(args.sigma >= 0, f"--sigma: must be >= 0, got {args.sigma}")
    check_output(args.output, [args.scene], "--output")
    spec = sim.load_scene(args.scene)
    cam = spec.camera()
    model = {
        "none": sim.NoiseModel.none,
        "gaussian": sim.NoiseModel.gaussian,
        "kinect": sim.NoiseModel.kinect,
    }[args.noise]
    hfov, vfov = fov_of(cam.intrinsics.fx, cam.intrinsics.fy, cam.width, cam.height)
    with (
        atomic_path(args.output, [args.scene], "--output") as tmp,
        OniWriter(tmp, cam.width, cam.height, fps=args.fps, hfov=hfov, vfov=vfov) as w,
    ):
        for i in range(args.frames):
            depth, _ = sim.render(spec.scene, cam, sim.Noise(model, args.sigma, args.seed + i))
            w.add(sim.to_millimetres(depth))
    print(
        f"{args.frames} frames of '{spec.name}' written to {args.output} (camera height "
        f"{spec.camera_height} m, pitch {spec.camera_pitch} rad: pass them to 'layerscan run')"
    )
    return 0


def _convert_source(args):
    """The depth frames of convert's inputs: one folder or TUM depth.txt, or image files."""
    from .sources import image_source, open_source

    if len(args.inputs) == 1 and (
        Path(args.inputs[0]).is_dir() or Path(args.inputs[0]).name == "depth.txt"
    ):
        src = open_source(
            args.inputs[0], scale=args.scale, depth_format=args.depth_format, fps=args.fps
        )
        _require(src.kind == "depth", f"{args.inputs[0]}: holds {src.kind}, not depth images")
        return src
    for p in args.inputs:
        if not Path(p).is_file():
            raise FileNotFoundError(f"no such depth image: '{p}'")
    return image_source(
        [Path(p) for p in args.inputs], None, args.scale, args.depth_format, args.fps
    )


def _cmd_convert(args) -> int:
    """Depth images into an .oni recording, or into a ROS 2 bag (a folder or .mcap output),
    which keeps the principal point; nothing is written when any input fails."""
    import shutil

    from .oni import OniWriter, fov_of
    from .outputs import atomic_path, check_output

    for name in ("fx", "fy"):
        v = getattr(args, name)
        _require(v > 0 and math.isfinite(v), f"--{name}: must be a positive number, got {v}")
    _require(args.fps >= 1, f"--fps: must be at least 1, got {args.fps}")
    to_bag = not args.output.lower().endswith(".oni")
    src = _convert_source(args)
    frames = list(src)  # every input read (and checked) before anything is written
    _require(bool(frames), "convert: no depth image")
    h, w = frames[0].depth.shape
    cx = (w - 1) / 2 if args.cx is None else args.cx
    cy = (h - 1) / 2 if args.cy is None else args.cy
    if to_bag:
        from .bag_writer import check_bag_output, write_depth_bag

        out = Path(args.output)
        bag_dir = out.parent / out.stem if out.suffix.lower() == ".mcap" else out
        check_bag_output(bag_dir)
        tmp = bag_dir.with_name(f".{bag_dir.name}.partial")
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            n = write_depth_bag(
                tmp,
                ((f.stamp_ns, f.depth) for f in frames),
                _core.Intrinsics(args.fx, args.fy, cx, cy),
            )
            tmp.rename(bag_dir)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        print(
            f"{n} depth images written to the ROS 2 bag {bag_dir} (with camera_info: fx "
            f"{args.fx:g} fy {args.fy:g} cx {cx:g} cy {cy:g})"
        )
        return 0
    if abs(cx - (w - 1) / 2) > 1e-9 or abs(cy - (h - 1) / 2) > 1e-9:
        raise ValueError(
            f"--cx/--cy: an .oni recording stores no principal point (players put it "
            f"at the centre, {(w - 1) / 2:g}, {(h - 1) / 2:g}); write a ROS 2 bag "
            f"instead (--output a folder or .mcap) to keep {cx:g}, {cy:g}"
        )
    check_output(args.output, args.inputs, "--output")
    with atomic_path(args.output, args.inputs, "--output") as tmp:
        hfov, vfov = fov_of(args.fx, args.fy, w, h)
        with OniWriter(tmp, w, h, fps=int(args.fps), hfov=hfov, vfov=vfov) as writer:
            for f in frames:
                writer.add(f.depth)
    print(f"{len(frames)} depth images written to {args.output}")
    return 0


def _cmd_eval(args) -> int:
    from .evaluation import format_table1, format_table2, run_eval

    from .outputs import atomic_output, atomic_path, check_output

    def progress(i, n):
        print(f"\r  scene {i}/{n}", end="", file=sys.stderr, flush=True)

    _require(args.scenes >= 1, f"--scenes: must be at least 1, got {args.scenes}")
    for path, flag in ((args.json, "--json"), (args.figure, "--figure")):
        if path:
            check_output(path, (), flag)
    config, _ = _config(args.config, args.preset)
    result = run_eval(
        count=args.scenes,
        seed=args.seed,
        progress=progress,
        noise=args.noise,
        config=config,
        scene_set=args.scene_set,
    )
    print(file=sys.stderr)
    print(format_table1(result))
    print()
    print(format_table2(result))
    if args.json:
        with atomic_output(args.json, (), "--json") as f:
            json.dump(result.to_json(), f, indent=2)
        print(f"\ntables written to {args.json}")
    if args.figure:
        from . import sim
        from .evaluation import default_config, describe_scene
        from .plotting import plot_description

        spec = sim.load_scene("paper_room")
        desc = describe_scene(_core.Extractor(default_config()), spec, 0.0, 0)
        with atomic_path(args.figure, (), "--figure") as tmp:
            plot_description(
                desc,
                tmp,
                scene=spec.scene,
                layers=[0, 2],
                title="Fig. 6: the paper-like scene, its 5 layers, landmarks of L1 and L3",
            )
        print(f"figure written to {args.figure}")
    return 0


def _bounds(field) -> str:
    """The closed bounds of a field as text: [0, inf), [0, 1], ..."""

    def text(v):
        return "inf" if v == math.inf else "-inf" if v == -math.inf else f"{v:.4g}"

    lo, hi = field["min"], field["max"]
    return f"{'(' if math.isinf(lo) else '['}{text(lo)}, {text(hi)}{')' if math.isinf(hi) else ']'}"


def parameter_table(preset=None) -> str:
    """The Markdown table of ExtractorConfig's fields, from the C++ field table: the defaults,
    or a preset's values."""
    values = _preset_config(preset).to_dict()
    head = "default" if preset is None else f"{preset}"
    rows = [
        f"| field | {head} | range | unit | meaning |",
        "|---|---|---|---|---|",
        "| `layer_heights` | `"
        + str(values["layer_heights"])
        + "` | rising | m | "
        + _core.ExtractorConfig.layer_heights_doc
        + " |",
    ]
    for f in _core.ExtractorConfig.fields():
        v = values[f["name"]]
        shown = f"{v:g}" if f["type"] == "double" else str(int(v))
        rows.append(f"| `{f['name']}` | {shown} | {_bounds(f)} | {f['unit']} | {f['doc']} |")
    return "\n".join(rows)


def _yaml_float(v: float) -> str:
    """A float YAML 1.1 reads back as one (its exponents need a mantissa with a dot)."""
    text = repr(float(v))
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"
    return text


def config_yaml(preset=None) -> str:
    """The config (defaults, or a preset's values) as a YAML file `--config` reads, each field
    with its unit and meaning as a comment."""
    values = _preset_config(preset).to_dict()
    doc = _core.ExtractorConfig.layer_heights_doc
    out = [
        f"# layerscan ExtractorConfig ({preset or 'defaults'}); pass it to --config",
        f"# {doc} [m]",
        "layer_heights: [" + ", ".join(_yaml_float(h) for h in values["layer_heights"]) + "]",
    ]
    for f in _core.ExtractorConfig.fields():
        v = values[f["name"]]
        shown = _yaml_float(v) if f["type"] == "double" else str(int(v))
        out.append(f"# {f['doc']} [{f['unit']}]")
        out.append(f"{f['name']}: {shown}")
    return "\n".join(out) + "\n"


def _cmd_config(args) -> int:
    _require(args.dump, "config: nothing to do; --dump prints the config as YAML")
    print(config_yaml(args.preset), end="")
    return 0


def _cmd_ros(args) -> int:
    try:
        from . import ros
    except ImportError as e:
        raise ValueError(str(e)) from None
    config, camera = _run_config(args)
    pose = {**DEFAULT_POSE, "floor_frames": 0, **_pose_of(args, camera)}  # the rules of 'run'
    return ros.main(
        ["layerscan", *args.ros_args],
        config,
        pose["height"],
        pose["pitch"],
        pose["roll"],
        pose["floor_frames"],
    )


def _cmd_batch(args) -> int:
    from . import batch

    _require(args.frames >= 0, f"--frames: must be >= 0 (0 = all), got {args.frames}")
    _run_config(args)  # a bad --config, --preset or --layers fails here, before any work
    summary = batch.run(
        args.inputs,
        args.out,
        batch.run_argv(args),
        workers=args.workers,
        ray=args.ray,
        force=args.force,
    )
    for e in summary["inputs"]:
        state = (
            "skipped (done)"
            if e.get("skipped")
            else f"error: {e['error']}"
            if e["error"]
            else f"{e['frames']} frames in {e['seconds']:.2f} s"
        )
        print(f"{e['input']}: {state}")
    done = len(summary["inputs"]) - summary["failed"]
    print(
        f"\n{done} of {len(summary['inputs'])} inputs described ({summary['frames']} frames, "
        f"{summary['seconds']:.2f} s, workers: {summary['workers']}); summary in "
        f"{Path(args.out) / batch.SUMMARY}"
    )
    return 1 if summary["failed"] else 0


def _cmd_params(args) -> int:
    print(parameter_table(args.preset))
    return 0


def add_run_outputs(p) -> None:
    """The outputs of 'layerscan run' (one input's files)."""
    p.add_argument("--realtime", action="store_true", help="recordings: play at the recorded rate")
    p.add_argument("--repeat", action="store_true", help="recordings: loop")
    p.add_argument("--record", help="record the stream to this .oni file")
    p.add_argument("--json", help="write each frame's description (JSON lines)")
    p.add_argument(
        "--bag-out",
        help="write a ROS 2 bag (MCAP) of every layer's LaserScan and the "
        "landmarks' MarkerArray to this new folder",
    )
    p.add_argument("--frame-id", default="base_link", help="frame_id of the bag's messages")
    p.add_argument("--picture", help="draw the last frame's layers, each with its landmarks (PNG)")
    p.add_argument(
        "--picture-3d", help="draw the last frame's layers stacked at their heights (PNG)"
    )
    p.add_argument(
        "--rerun", action="store_true", help="show the layers live in a rerun viewer (rerun extra)"
    )
    p.add_argument("--rerun-save", help="write the rerun view to this .rrd file instead")


def add_pose_and_config_options(p) -> None:
    """The camera pose (or --floor auto) and the config (--preset, --config, --layers): shared
    by 'run', 'batch' and 'ros'."""
    p.add_argument(
        "--height",
        type=float,
        help=f"camera height above the ground (m; default {DEFAULT_POSE['height']:g})",
    )
    p.add_argument(
        "--pitch",
        type=float,
        help=f"camera pitch, positive down (rad; default {DEFAULT_POSE['pitch']:g})",
    )
    p.add_argument(
        "--roll", type=float, help=f"camera roll (rad; default {DEFAULT_POSE['roll']:g})"
    )
    p.add_argument(
        "--floor",
        choices=["auto"],
        help="'auto': the pose from the floor seen in the first --floor-frames frames",
    )
    p.add_argument("--floor-frames", type=int, default=10, help="frames --floor auto looks at")
    p.add_argument(
        "--preset",
        choices=_core.ExtractorConfig.preset_names(),
        help="the sensor's config (default: kinect); --config fields go on top",
    )
    p.add_argument("--config", help="JSON/YAML file of ExtractorConfig fields and a camera pose")
    p.add_argument(
        "--layers",
        help="layer_heights: the bands' boundaries (m), comma-separated, rising: 0.1,0.3,0.5 gives two layers",
    )


def add_run_options(p) -> None:
    """How 'layerscan run' reads and describes a source: the options 'layerscan batch' passes
    on to it."""
    add_pose_and_config_options(p)
    p.add_argument("--frames", type=int, default=0, help="stop after N frames (0 = all)")
    add_source_options(p)
    p.add_argument(
        "--fps", type=float, default=30.0, help="files without stamps: frame i is stamped i / fps"
    )
    p.add_argument("--timing", action="store_true", help="JSON lines: also each frame's timing_ms")


def add_source_options(p) -> None:
    """How files are read: a bag's topic, depth images' intrinsics, unit and encoding."""
    lens = _core.Intrinsics()
    p.add_argument(
        "--topic",
        help="ROS bags: the topic to read (default: the one depth image, "
        "point cloud or laser scan topic)",
    )
    for name in ("fx", "fy", "cx", "cy"):
        p.add_argument(
            f"--{name}",
            type=float,
            help=f"depth images, bags without camera_info: {name} (px; default "
            f"{getattr(lens, name):g})",
        )
    p.add_argument(
        "--scale",
        type=float,
        help="depth images: metres per unit (default 0.001; TUM's depth.txt 0.0002)",
    )
    p.add_argument(
        "--depth-format",
        choices=DEPTH_FORMATS,
        default="raw",
        help="depth images: the dataset's encoding",
    )


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="layerscan", description=__doc__)
    lens = _core.Intrinsics()  # the Kinect's nominal intrinsics, C++ Intrinsics' defaults
    p.add_argument("--version", action="version", version=_core.__version__)
    sub = p.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="play the bundled recording through the grabber and draw it")
    d.add_argument("--output", default="demo.png", help="PNG picture of the layers")
    d.add_argument("--json", help="also write each frame's description (JSON lines)")
    d.add_argument("--frames", type=int, default=0, help="stop after N frames (0 = all)")
    d.set_defaults(func=_cmd_demo)

    r = sub.add_parser(
        "run",
        help="describe a Kinect, an .oni recording, a ROS bag, .pcd files, "
        "depth images or a CARMEN log",
    )
    r.add_argument(
        "source",
        help="'kinect' (the first OpenNI2 device), a device URI, an .oni file, "
        "a ROS bag (ROS 2 folder, .mcap, ROS 1 .bag), a .pcd file or folder, "
        "depth images (a file, a folder, TUM's depth.txt) or a CARMEN log",
    )
    add_run_options(r)
    add_run_outputs(r)
    r.set_defaults(func=_cmd_run)

    b = sub.add_parser(
        "batch",
        help="describe many recordings into OUT/<stem>.jsonl (as 'run --json') "
        "and OUT/summary.json, in parallel processes or on Ray",
    )
    b.add_argument("inputs", nargs="+", help="files, folders and globs of any source 'run' reads")
    b.add_argument("--out", required=True, help="output folder")
    b.add_argument("--workers", type=int, help="parallel processes (default: one per core)")
    b.add_argument(
        "--ray",
        metavar="ADDRESS",
        help="run the inputs as Ray tasks: a cluster address, or 'local' (the ray extra)",
    )
    b.add_argument("--force", action="store_true", help="redo inputs whose output exists")
    add_run_options(b)
    b.set_defaults(func=_cmd_batch)

    m = sub.add_parser("simulate", help="render a scene into an .oni recording")
    m.add_argument("scene", help="bundled scene name or scene file (JSON/YAML)")
    m.add_argument("--output", required=True, help=".oni file to write")
    m.add_argument("--frames", type=int, default=5)
    m.add_argument("--fps", type=int, default=30)
    m.add_argument("--noise", choices=["none", "gaussian", "kinect"], default="kinect")
    m.add_argument(
        "--sigma", type=float, default=0.0, help="Gaussian sigma or Kinect base noise (m)"
    )
    m.add_argument("--seed", type=int, default=0)
    m.set_defaults(func=_cmd_simulate)

    c = sub.add_parser(
        "convert", help="turn depth images (PNG/TIFF/PGM) into an .oni recording or a ROS 2 bag"
    )
    c.add_argument(
        "inputs",
        nargs="+",
        help="16-bit depth images in frame order, a folder of them or TUM's depth.txt",
    )
    c.add_argument(
        "--output",
        required=True,
        help="an .oni file, or a ROS 2 bag (a new folder, or NAME.mcap: the folder NAME)",
    )
    c.add_argument(
        "--scale",
        type=float,
        help="metres per unit of the images (default 0.001; TUM's depth.txt 0.0002)",
    )
    c.add_argument("--depth-format", choices=DEPTH_FORMATS, default="raw")
    c.add_argument("--fx", type=float, default=lens.fx)
    c.add_argument("--fy", type=float, default=lens.fy)
    c.add_argument("--cx", type=float, help="principal point (px; default the centre); bags only")
    c.add_argument("--cy", type=float, help="principal point (px; default the centre); bags only")
    c.add_argument("--fps", type=int, default=30)
    c.set_defaults(func=_cmd_convert)

    k = sub.add_parser("calibrate", help="the camera pose from the floor: height, pitch, roll")
    k.add_argument(
        "source",
        help="'kinect', a device URI, an .oni recording, or what 'run' reads with depth or "
        "clouds: depth images (a file, a folder, TUM's depth.txt), .pcd files, a ROS bag",
    )
    k.add_argument("--frames", type=int, default=10, help="the first N frames are pooled")
    k.add_argument("--output", help="write the pose as a config file (JSON, or YAML by suffix)")
    add_source_options(k)
    k.set_defaults(func=_cmd_calibrate)

    e = sub.add_parser("eval", help="reproduce the paper's Tables I and II on the simulator")
    e.add_argument("--scenes", type=int, default=50, help="the paper-like scene + N-1 random ones")
    e.add_argument("--seed", type=int, default=0, help="seed of the random scenes and noise")
    e.add_argument(
        "--noise",
        choices=["gaussian", "kinect"],
        default="gaussian",
        help="gaussian: the paper's sigma 0 / 0.01 / 0.02 m; kinect: structured-light "
        "noise on rooms up to 8 m deep",
    )
    e.add_argument(
        "--scene-set",
        choices=["paper", "rooms"],
        help="paper: the paper-like room and random rooms (gaussian's default); rooms: "
        "deep rooms with near boxes (kinect's default)",
    )
    e.add_argument(
        "--preset",
        choices=_core.ExtractorConfig.preset_names(),
        help="the sensor's config (default: kinect); --config fields go on top",
    )
    e.add_argument("--config", help="JSON/YAML file of ExtractorConfig fields")
    e.add_argument("--json", help="write the tables as JSON")
    e.add_argument("--figure", help="write a figure like the paper's Fig. 6 (PNG)")
    e.set_defaults(func=_cmd_eval)
    t = sub.add_parser("params", help="print the table of ExtractorConfig's fields (Markdown)")
    t.add_argument(
        "--preset",
        choices=_core.ExtractorConfig.preset_names(),
        help="print a sensor preset's values instead of the defaults",
    )
    t.set_defaults(func=_cmd_params)
    o = sub.add_parser(
        "ros",
        help="run the ROS 2 node: depth images in, layer scans and landmark "
        "markers out (needs the ros extra); ROS arguments after --ros-args",
    )
    add_pose_and_config_options(o)
    o.set_defaults(func=_cmd_ros, ros_args=[])
    g = sub.add_parser("config", help="print the config as a YAML file for --config")
    g.add_argument("--dump", action="store_true", help="print every field with its value")
    g.add_argument(
        "--preset",
        choices=_core.ExtractorConfig.preset_names(),
        help="a sensor preset's values instead of the defaults",
    )
    g.set_defaults(func=_cmd_config)
    return p


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"layerscan: warning: {message}", file=sys.stderr if file is None else file)


def main(argv=None) -> int:
    import warnings

    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = []
    if "--ros-args" in argv:  # the ROS node's own arguments (remappings, parameters, ...)
        i = argv.index("--ros-args")
        argv, ros_args = argv[:i], argv[i:]
    args = build_parser().parse_args(argv)
    if ros_args:
        if args.command != "ros":
            raise SystemExit("layerscan: error: --ros-args belongs to 'layerscan ros'")
        args.ros_args = ros_args
    shown, warnings.showwarning = warnings.showwarning, _show_warning
    try:
        return args.func(args)
    except (ValueError, OSError, _core.GrabberError) as e:
        print(f"layerscan: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    finally:
        warnings.showwarning = shown


if __name__ == "__main__":
    sys.exit(main())
