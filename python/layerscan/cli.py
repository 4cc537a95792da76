# SPDX-License-Identifier: BSD-3-Clause
"""The layerscan command line: demo, eval, and the tools around them."""

from __future__ import annotations

import argparse
import json
import sys

from . import _core


def _cmd_demo(args) -> int:
    from . import sim
    from .plotting import plot_description
    from .report import landmark_table

    spec = sim.load_scene(args.scene)
    cam = spec.camera()
    depth, _ = sim.render(spec.scene, cam, sim.Noise(sim.NoiseModel.gaussian, args.sigma, 1)
                          if args.sigma > 0 else sim.Noise())
    ex = _core.Extractor(_core.ExtractorConfig())
    desc = ex.process_depth(depth, cam.intrinsics, cam.T_base_camera)
    print(f"scene '{spec.name}': {spec.description}")
    print(landmark_table(desc))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(desc.to_dict(), f)
        print(f"description written to {args.json}")
    plot_description(desc, args.output, scene=spec.scene, title=f"layerscan demo: {spec.name}")
    print(f"picture written to {args.output}")
    return 0


def _cmd_eval(args) -> int:
    from .evaluation import format_table1, format_table2, run_eval

    def progress(i, n):
        print(f"\r  scene {i}/{n}", end="", file=sys.stderr, flush=True)

    result = run_eval(count=args.scenes, seed=args.seed, progress=progress)
    print(file=sys.stderr)
    print(format_table1(result))
    print()
    print(format_table2(result))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result.to_json(), f, indent=2)
        print(f"\ntables written to {args.json}")
    if args.figure:
        from . import sim
        from .evaluation import default_config, describe
        from .plotting import plot_description

        spec = sim.load_scene("paper_room")
        desc = describe(_core.Extractor(default_config()), spec, 0.0, 0)
        plot_description(desc, args.figure, scene=spec.scene, layers=[0, 2],
                         title="Fig. 6: the paper-like scene, its 5 layers, landmarks of L1 and L3")
        print(f"figure written to {args.figure}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="layerscan", description=__doc__)
    p.add_argument("--version", action="version", version=_core.__version__)
    sub = p.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="describe a bundled simulated scene and draw it")
    d.add_argument("--scene", default="paper_room", help="bundled scene name or scene file")
    d.add_argument("--sigma", type=float, default=0.01, help="depth noise (m)")
    d.add_argument("--output", default="demo.png", help="PNG picture of the layers")
    d.add_argument("--json", help="also write the description as JSON")
    d.set_defaults(func=_cmd_demo)

    e = sub.add_parser("eval", help="reproduce the paper's Tables I and II on the simulator")
    e.add_argument("--scenes", type=int, default=50, help="the paper-like scene + N-1 random ones")
    e.add_argument("--seed", type=int, default=0, help="seed of the random scenes and noise")
    e.add_argument("--json", help="write the tables as JSON")
    e.add_argument("--figure", help="write a figure like the paper's Fig. 6 (PNG)")
    e.set_defaults(func=_cmd_eval)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, OSError) as e:
        print(f"layerscan: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
