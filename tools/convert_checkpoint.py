#!/usr/bin/python3
"""Converts an official PVN3D checkpoint (.pth.tar) and its object files to a pvn3d-vk model file.

  /usr/bin/python3 tools/convert_checkpoint.py --checkpoint pvn3d_best.pth.tar --config full \
      --classes dataset_config/classes.txt --keypoints-dir ycb_object_kps \
      --radius dataset_config/radius.txt --symmetric 13,16,19,20,21 --out ycb.pvn3d

The official object files are in github.com/ethnhe/PVN3D: YCB-Video's under
pvn3d/datasets/ycb/ (dataset_config/classes.txt and radius.txt, ycb_object_kps/{class}/), LineMOD's
under pvn3d/datasets/linemod/ (lm_obj_kps/{class}/, dataset_config/models_info.yml for diameters).

The class count is the number of names in --classes plus the background. Every value the converter
makes up (a radius or diameter from the corner box) is named in a note; a checkpoint that does not
fit the configuration is refused with its first problems and the configuration it does fit, and
nothing is written.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from pvn3d_ref import checkpoint, model_file  # noqa: E402
from pvn3d_ref import config as cfg  # noqa: E402


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="official .pth.tar (model_state inside)")
    p.add_argument("--config", default="full", help="full, tiny, or a configuration JSON file")
    p.add_argument("--classes", required=True, help="object names, one a line, no background")
    p.add_argument("--keypoints-dir", required=True,
                   help="folder with {class}/farthest.txt and {class}/corners.txt per class")
    p.add_argument("--keypoints-file", default="farthest.txt",
                   help="keypoint file name in each class folder (default farthest.txt)")
    p.add_argument("--radius", help="radius per object, metres, one a line (YCB radius.txt); "
                                    "default: half the diagonal of corners.txt's box")
    p.add_argument("--diameters", help="diameter per object, metres, one a line; default: "
                                       "--models-info, else the box diagonal")
    p.add_argument("--models-info", help="LineMOD's dataset_config/models_info.yml or a BOP "
                                         "models_info.json (diameters in mm)")
    p.add_argument("--object-ids", help="comma-separated --models-info id of each class (default: "
                                        "LineMOD's ids for LineMOD names, else 1, 2, ...)")
    p.add_argument("--symmetric", default="",
                   help="comma-separated symmetric class ids, 1-based (YCB 13,16,19,20,21)")
    p.add_argument("--dataset", choices=["auto", "ycb", "linemod"], default="auto",
                   help="conventions (channel order, depth filling, normals, voting); auto: "
                        "linemod for one object, ycb otherwise")
    p.add_argument("--channel-order", choices=["rgb", "bgr"],
                   help="override the dataset's channel order (PVN3D: YCB rgb, LineMOD bgr)")
    p.add_argument("--out", required=True, help="the model file to write")
    return p.parse_args(argv)


def convert(args):
    names = checkpoint.read_classes(args.classes)
    c = cfg.load(args.config, num_classes=len(names) + 1)
    symmetric = checkpoint.parse_symmetric(args.symmetric, names)
    if args.diameters and args.models_info:
        raise checkpoint.CheckpointError("give --diameters or --models-info, not both")
    diameters, object_notes = None, []
    if args.models_info:
        ids = None
        if args.object_ids:
            try:
                ids = [int(i) for i in args.object_ids.split(",")]
            except ValueError:
                raise checkpoint.CheckpointError(
                    f"--object-ids '{args.object_ids}' is not a list of ids") from None
        diameters, note = checkpoint.diameters_from_models_info(args.models_info, names, ids)
        object_notes.append(note)
    objects, notes = checkpoint.read_objects(
        names, args.keypoints_dir, c["num_keypoints"], args.keypoints_file, args.radius,
        args.diameters, symmetric, diameters)
    object_notes += notes
    state, notes = checkpoint.load_model_state(args.checkpoint)
    notes = object_notes + notes
    checkpoint.check_state(c, state, args.checkpoint)
    dataset = args.dataset if args.dataset != "auto" else ("linemod" if len(names) == 1 else "ycb")
    overrides = {"channel_order": args.channel_order} if args.channel_order else None
    source = (f"converted from {os.path.basename(args.checkpoint)} "
              f"(sha256 {checkpoint.sha256(args.checkpoint)}) by tools/convert_checkpoint.py")
    model_file.write(args.out, c, state, ["background"] + names, objects, dataset, source,
                     overrides)
    return c, dataset, notes


def main(argv=None):
    args = parse_args(argv)
    try:
        c, dataset, notes = convert(args)
    except (checkpoint.CheckpointError, ValueError, OSError) as e:
        print(f"convert_checkpoint: {e}", file=sys.stderr)
        return 1
    for n in notes:
        print(f"convert_checkpoint: {n}", file=sys.stderr if n.startswith("warning") else sys.stdout)
    print(f"convert_checkpoint: wrote {args.out} ({c['name']}, {c['num_classes']} classes, "
          f"{dataset} conventions)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
