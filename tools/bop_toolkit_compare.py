#!/usr/bin/python3
"""Runs the official BOP toolkit (github.com/thodan/bop_toolkit) on a BOP dataset and a BOP19
results CSV, and compares its per-estimate errors and average recalls with `pvn3d eval`'s.

    /usr/bin/python3 tools/bop_toolkit_compare.py --toolkit ~/bop_toolkit \\
        --dataset data/synth --csv results/pvn3dvk_synth-test.csv --pvn3d build/pvn3d

The toolkit stays unmodified: it is copied into --work (default: a temporary folder) and only the
copy gets the two additions a new dataset needs (docs/evaluation.md): the dataset's entry in
bop_toolkit_lib/dataset_params.py (object ids, scene ids, image size) and its VSD tolerance in
the `vsd_deltas` parameters of scripts/eval_bop19_pose.py. Then it runs the toolkit's
check_results_bop19.py and eval_bop19_pose.py (vispy renderer; headless through Mesa's EGL
surfaceless platform), reads its errors_*.json and scores_*.json, runs
`pvn3d eval --predictions CSV` and prints both side by side with the differences.

--record DIR writes what the toolkit computed as small JSON files (toolkit_errors.json: every
scored estimate's VSD / MSSD / MSPD against every instance; toolkit_scores.json: the average
recalls, the recall at every threshold and per object): tests/data/bop_toolkit holds such a
record, which the CI test BopToolkit.* compares with our evaluation, since CI has no toolkit.

Debian packages the toolkit needs: python3-numpy python3-scipy python3-opencv python3-png
python3-imageio python3-vispy python3-opengl libegl-mesa0 (llvmpipe renders the depth).
"""

import argparse
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

# The stated tolerances (see docs/evaluation.md): MSSD and MSPD are the same arithmetic on the
# same points; VSD renders with OpenGL in the toolkit and with our rasteriser in pvn3d, which
# differ where a triangle edge passes within float rounding / llvmpipe's 1/256-pixel snapping of
# a pixel centre.
TOL_MSSD_MSPD_REL = 1e-6
TOL_VSD_ABS = 0.01  # per estimate and tau (measured: 0.0022)
TOL_AR_ABS = 0.002  # AR_VSD, AR_MSSD, AR_MSPD, AR, overall and per object (measured: 0)


def toolkit_name(folder):
    name = re.sub(r"[^A-Za-z0-9]", "", os.path.basename(os.path.normpath(folder)))
    return name or "dataset"


def split_parts(split):
    if "_" in split:
        s, t = split.split("_", 1)
        return s, t
    return split, None


def dataset_facts(dataset):
    models_info = json.load(open(os.path.join(dataset, "models_eval", "models_info.json")))
    obj_ids = sorted(int(k) for k in models_info)
    sym_ids = [i for i in obj_ids if models_info[str(i)].get("symmetries_discrete") or
               models_info[str(i)].get("symmetries_continuous")]
    cam = json.load(open(os.path.join(dataset, "camera.json")))
    return obj_ids, sym_ids, (int(cam["width"]), int(cam["height"]))


def add_before(text, anchor, addition, what):
    """Inserts `addition` before the unique `anchor` in `text`."""
    if text.count(anchor) != 1:
        raise SystemExit("cannot add %s: the toolkit's code is not as expected (%r found %d times)"
                         % (what, anchor, text.count(anchor)))
    i = text.index(anchor)
    return text[:i] + addition + text[i:]


def add_dict_entries(text, anchor_end, entries):
    """Adds entries[k] as the last item of the k-th dict literal closed by `anchor_end`."""
    if text.count(anchor_end) != len(entries):
        raise SystemExit("cannot add the dataset: the toolkit's dataset_params.py is not as "
                         "expected (%r found %d times)" % (anchor_end, text.count(anchor_end)))
    out, pos = "", 0
    for entry in entries:
        i = text.index(anchor_end, pos)
        head = text[pos:i].rstrip()
        out += head + ("" if head.endswith(",") else ",") + "\n        " + entry + anchor_end
        pos = i + len(anchor_end)
    return out + text[pos:]


def register_dataset(toolkit, name, split, obj_ids, sym_ids, scene_ids, im_size):
    """The dataset_params.py entry and the eval_bop19_pose.py VSD tolerance, in the copy."""
    path = os.path.join(toolkit, "bop_toolkit_lib", "dataset_params.py")
    text = open(path).read()
    if '"%s"' % name not in text:
        # get_model_params: the obj_ids and symmetric_obj_ids dicts.
        text = add_dict_entries(text, "\n    }[dataset_name]",
                                ['"%s": %s' % (name, obj_ids), '"%s": %s' % (name, sym_ids)])
        branch = ('    # pvn3d-vk synthetic dataset (tools/bop_toolkit_compare.py).\n'
                  '    elif dataset_name == "%s":\n'
                  '        p["scene_ids"] = %s\n'
                  '        p["im_size"] = (%d, %d)\n\n' % (name, scene_ids, im_size[0], im_size[1]))
        text = add_before(text, '    else:\n        raise ValueError("Unknown BOP dataset',
                          branch, "the get_split_params branch")
        open(path, "w").write(text)
    path = os.path.join(toolkit, "scripts", "eval_bop19_pose.py")
    text = open(path).read()
    if '"%s": 15' % name not in text:
        text = add_before(text, '                "hb": 15,', '                "%s": 15,\n' % name,
                          "the VSD tolerance")
        open(path, "w").write(text)


def run(cmd, env, log):
    print("+ " + " ".join(cmd), flush=True)
    with open(log, "a") as f:
        r = subprocess.run(cmd, env=env, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        raise SystemExit("failed (exit %d): %s; see %s" % (r.returncode, " ".join(cmd), log))


def read_toolkit(eval_dir, result_name):
    """The toolkit's errors per estimate and its scores."""
    base = os.path.join(eval_dir, result_name)
    estimates = {}

    def entry(e):
        key = (e["scene_id"], e["im_id"], e["obj_id"], e["est_id"])
        return estimates.setdefault(key, {"scene_id": e["scene_id"], "im_id": e["im_id"],
                                          "obj_id": e["obj_id"], "est_id": e["est_id"],
                                          "score": e["score"], "errors": {}})

    taus = []
    for d in sorted(glob.glob(os.path.join(base, "error=vsd_*"))):
        taus.append(float(re.search(r"tau=([0-9.]+)", d).group(1)))
    taus.sort()
    for d in glob.glob(os.path.join(base, "error=*")):
        kind = re.search(r"error=([a-z]+)_", d).group(1)
        tau = re.search(r"tau=([0-9.]+)", d)
        for f in glob.glob(os.path.join(d, "errors_*.json")):
            for e in json.load(open(f)):
                est = entry(e)
                for gt_id, values in e["errors"].items():
                    g = est["errors"].setdefault(gt_id, {"vsd": [None] * len(taus)})
                    v = values[0]
                    v = None if v is None or (isinstance(v, float) and math.isinf(v)) else v
                    if kind == "vsd":
                        g["vsd"][taus.index(float(tau.group(1)))] = v
                    else:
                        g[kind] = v
    final = json.load(open(os.path.join(base, "scores_bop19.json")))
    scores = {"ar": final["bop19_average_recall"],
              "ar_vsd": final["bop19_average_recall_vsd"],
              "ar_mssd": final["bop19_average_recall_mssd"],
              "ar_mspd": final["bop19_average_recall_mspd"]}
    per_object, recalls = {}, {"vsd": [], "mssd": [], "mspd": []}
    for kind in ("vsd", "mssd", "mspd"):
        dirs = sorted(glob.glob(os.path.join(base, "error=%s_*" % kind)),
                      key=lambda d: float(re.search(r"tau=([0-9.]+)", d).group(1))
                      if kind == "vsd" else 0)
        obj_sums, count = {}, 0
        for d in dirs:
            files = sorted(glob.glob(os.path.join(d, "scores_th=*.json")),
                           key=lambda f: float(re.search(r"th=([0-9.]+)", f).group(1)))
            for f in files:
                s = json.load(open(f))
                recalls[kind].append(s["recall"])
                count += 1
                for obj, r in s["obj_recalls"].items():
                    obj_sums[int(obj)] = obj_sums.get(int(obj), 0.0) + r
                scores["targets"] = s["targets_count"]
        for obj, total in obj_sums.items():
            per_object.setdefault(obj, {})["ar_" + kind] = total / count
    for obj, o in per_object.items():
        o["ar"] = (o["ar_vsd"] + o["ar_mssd"] + o["ar_mspd"]) / 3
    scores["recall_vsd"], scores["recall_mssd"], scores["recall_mspd"] = (
        recalls["vsd"], recalls["mssd"], recalls["mspd"])
    scores["objects"] = {str(k): v for k, v in sorted(per_object.items())}
    return sorted(estimates.values(), key=lambda e: (e["scene_id"], e["im_id"], e["obj_id"],
                                                     e["est_id"])), scores


def compare(ours, toolkit_estimates, toolkit_scores):
    """Prints the differences; returns whether they are within the stated tolerances."""
    mine = {(e["scene_id"], e["im_id"], e["obj_id"], e["est_id"]): e
            for e in ours["bop19"]["estimates"]}
    ok = True
    worst = {"vsd": 0.0, "mssd": 0.0, "mspd": 0.0}
    if len(mine) != len(toolkit_estimates):
        print("estimate count differs: ours %d, toolkit %d" % (len(mine), len(toolkit_estimates)))
        ok = False
    for t in toolkit_estimates:
        key = (t["scene_id"], t["im_id"], t["obj_id"], t["est_id"])
        if key not in mine:
            print("estimate %s: the toolkit scored it, we did not" % (key,))
            ok = False
            continue
        errs = {str(g["gt_id"]): g for g in mine[key]["errors"]}
        for gt_id, te in t["errors"].items():
            g = errs.get(gt_id)
            if g is None:
                print("estimate %s gt %s: missing in ours" % (key, gt_id))
                ok = False
                continue
            for k in ("mssd", "mspd"):
                a, b = g[k], te.get(k)
                if (a is None) != (b is None):
                    ok = False
                    print("estimate %s gt %s %s: ours %s, toolkit %s" % (key, gt_id, k, a, b))
                elif a is not None:
                    rel = abs(a - b) / max(abs(b), 1e-9)
                    worst[k] = max(worst[k], rel)
            for a, b in zip(g["vsd"], te["vsd"]):
                worst["vsd"] = max(worst["vsd"], abs(a - b))
    print("per estimate: max |VSD difference| %.5f (tolerance %g), max relative MSSD %.2e, "
          "MSPD %.2e (tolerance %g)" % (worst["vsd"], TOL_VSD_ABS, worst["mssd"], worst["mspd"],
                                          TOL_MSSD_MSPD_REL))
    ok = ok and worst["vsd"] <= TOL_VSD_ABS and worst["mssd"] <= TOL_MSSD_MSPD_REL and \
        worst["mspd"] <= TOL_MSSD_MSPD_REL
    b = ours["bop19"]
    print("%-10s %10s %10s %10s" % ("", "ours", "toolkit", "diff"))
    for k in ("ar", "ar_vsd", "ar_mssd", "ar_mspd"):
        d = b[k] - toolkit_scores[k]
        print("%-10s %10.5f %10.5f %+10.5f" % (k, b[k], toolkit_scores[k], d))
        ok = ok and abs(d) <= TOL_AR_ABS
    for o in b["objects"]:
        t = toolkit_scores["objects"].get(str(o["obj_id"]))
        if t is None:
            continue
        for k in ("ar", "ar_vsd", "ar_mssd", "ar_mspd"):
            d = o[k] - t[k]
            ok = ok and abs(d) <= TOL_AR_ABS
        print("object %-3d AR ours %.5f toolkit %.5f" % (o["obj_id"], o["ar"], t["ar"]))
    print("PASS: within the stated tolerances" if ok else "FAIL: outside the stated tolerances")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--toolkit", required=True, help="a checkout of github.com/thodan/bop_toolkit")
    ap.add_argument("--dataset", required=True, help="the BOP dataset folder")
    ap.add_argument("--csv", required=True, help="a BOP19 results CSV")
    ap.add_argument("--split", default="test")
    ap.add_argument("--method", default="pvn3dvk", help="the method name in the result file name")
    ap.add_argument("--pvn3d", default="build/pvn3d", help="the pvn3d binary ('' to skip ours)")
    ap.add_argument("--work", help="scratch folder (default: a new temporary one)")
    ap.add_argument("--record", help="write toolkit_errors.json and toolkit_scores.json here")
    args = ap.parse_args()

    dataset = os.path.abspath(args.dataset)
    name = toolkit_name(dataset)
    split, split_type = split_parts(args.split)
    work = os.path.abspath(args.work or tempfile.mkdtemp(prefix="bop_toolkit_compare_"))
    toolkit = os.path.join(work, "toolkit")
    if os.path.exists(toolkit):
        shutil.rmtree(toolkit)
    shutil.copytree(args.toolkit, toolkit, ignore=shutil.ignore_patterns(".git"))

    obj_ids, sym_ids, im_size = dataset_facts(dataset)
    split_dir = os.path.join(dataset, args.split)
    scene_ids = sorted(int(d) for d in os.listdir(split_dir) if re.fullmatch(r"\d{6}", d))
    register_dataset(toolkit, name, split, obj_ids, sym_ids, scene_ids, im_size)

    datasets = os.path.join(work, "datasets")
    os.makedirs(datasets, exist_ok=True)
    link = os.path.join(datasets, name)
    if os.path.lexists(link):
        os.remove(link)
    os.symlink(dataset, link)
    results = os.path.join(work, "results")
    os.makedirs(results, exist_ok=True)
    result_file = "%s_%s-%s%s.csv" % (args.method, name, split,
                                      "-" + split_type if split_type else "")
    shutil.copy(args.csv, os.path.join(results, result_file))
    eval_dir = os.path.join(work, "eval")
    # eval_bop19_pose.py starts its steps as `python ...`: make that this Python.
    bindir = os.path.join(work, "bin")
    os.makedirs(bindir, exist_ok=True)
    shim = os.path.join(bindir, "python")
    if not os.path.exists(shim):
        os.symlink(sys.executable, shim)
    # Debian 12's python3-imageio (2.4) predates the imageio.v2 module the toolkit imports (its
    # imread / imwrite are 2.4's): alias it, outside the toolkit.
    shimdir = os.path.join(work, "shim")
    os.makedirs(shimdir, exist_ok=True)
    with open(os.path.join(shimdir, "sitecustomize.py"), "w") as f:
        f.write("import sys\ntry:\n    import imageio.v2\nexcept ImportError:\n"
                "    import imageio\n    imageio.v2 = imageio\n"
                "    sys.modules['imageio.v2'] = imageio\n")
    env = dict(os.environ, BOP_PATH=datasets, BOP_RESULTS_PATH=results, BOP_EVAL_PATH=eval_dir,
               PYTHONPATH=shimdir + os.pathsep + toolkit, PATH=bindir + os.pathsep + os.environ.get("PATH", ""),
               PYOPENGL_PLATFORM="egl", EGL_PLATFORM="surfaceless", BOP_NUM_WORKERS="1")
    log = os.path.join(work, "toolkit.log")
    run([sys.executable, os.path.join(toolkit, "scripts", "check_results_bop19.py"),
         "--result_filenames=" + result_file], env, log)
    if "Check msg: OK" not in open(log).read():
        raise SystemExit("check_results_bop19.py did not say OK; see " + log)
    run([sys.executable, os.path.join(toolkit, "scripts", "eval_bop19_pose.py"),
         "--renderer_type=vispy", "--num_workers=1", "--result_filenames=" + result_file],
        env, log)
    estimates, scores = read_toolkit(eval_dir, os.path.splitext(result_file)[0])
    print("toolkit: check_results OK; AR %.5f (VSD %.5f, MSSD %.5f, MSPD %.5f), %d estimates, "
          "%s targets" % (scores["ar"], scores["ar_vsd"], scores["ar_mssd"], scores["ar_mspd"],
                          len(estimates), scores.get("targets")))
    if args.record:
        os.makedirs(args.record, exist_ok=True)
        with open(os.path.join(args.record, "toolkit_errors.json"), "w") as f:
            json.dump(estimates, f, indent=0, sort_keys=True)
        with open(os.path.join(args.record, "toolkit_scores.json"), "w") as f:
            json.dump(scores, f, indent=1, sort_keys=True)
        print("recorded in " + args.record)
    if args.pvn3d:
        out = os.path.join(work, "ours")
        os.makedirs(out, exist_ok=True)
        subprocess.run([args.pvn3d, "eval", "--dataset", dataset, "--split", args.split,
                        "--predictions", args.csv, "--out", os.path.join(out, "results.json")],
                       check=True, stdout=subprocess.DEVNULL)
        ours = json.load(open(os.path.join(out, "results.json")))
        return 0 if compare(ours, estimates, scores) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
