#!/usr/bin/python3
"""The conformance suite as a driver vendor reads it: one run of the conformance binary, then a
table per op (cases, passed, worst errors) on stdout and the same as JSON.

  /usr/bin/python3 tools/conformance_report.py --json conformance.json
  PVN3D_DEVICE=1 /usr/bin/python3 tools/conformance_report.py --json gpu.json
  PVN3D_VALIDATION=0 /usr/bin/python3 tools/conformance_report.py   # a bare driver, no layer
  /usr/bin/python3 tools/conformance_report.py -- --gtest_filter='table/Gemm*'

Every case is a test of build/tests/pvn3d_conformance_tests (one gtest run, all in one process);
its op is the test suite's name ("table/GemmConformance" -> "Gemm"). The worst errors are the
largest max_abs, max_rel and NMSE that the case's "[conformance]" lines printed (integer outputs
compare exactly and print none). Pass or fail is gtest's verdict for the case. Exit status: 0
when every case passed, 1 otherwise (or when the binary could not run, e.g. PVN3D_DEVICE names no
device: its message is printed once), 2 for a bad command line. Standard library only.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_BINARY = os.path.join(ROOT, "build", "tests", "pvn3d_conformance_tests")
RUN = re.compile(r"^\[ RUN      \] (\S+)")
CONFORMANCE = re.compile(r"^\[conformance\] (\S+)\s+(.*)$")
METRIC = re.compile(r"\b(max_abs|max_rel|nmse)=([-+0-9.eE]+|inf|nan)")
DEVICE = re.compile(r"^\[device\] (.*)$")


def op_name(suite):
    """'table/GemmConformance' -> 'Gemm'; 'tiny/NetworkGolden' -> 'NetworkGolden'."""
    name = suite.split("/")[-1]
    return name[:-len("Conformance")] if name.endswith("Conformance") and name != "Conformance" \
        else name


def parse(log, results):
    """The report from the binary's stdout (`log`) and its gtest JSON (`results`, parsed)."""
    device = None
    metrics = {}  # full test name -> {max_abs, max_rel, nmse}
    current = None
    for line in log.splitlines():
        m = DEVICE.match(line)
        if m and device is None:
            device = m.group(1)
        m = RUN.match(line)
        if m:
            current = m.group(1)
            continue
        m = CONFORMANCE.match(line)
        if m and current:
            worst = metrics.setdefault(current, {})
            for key, value in METRIC.findall(m.group(2)):
                v = float(value)
                worst[key] = v if key not in worst or not (v <= worst[key]) else worst[key]
    ops = {}
    for suite in results.get("testsuites", []):
        for case in suite.get("testsuite", []):
            full = f"{suite['name']}.{case['name']}"
            if case.get("result") == "SUPPRESSED" or case.get("status") == "NOTRUN":
                continue
            entry = ops.setdefault(op_name(suite["name"]), {
                "op": op_name(suite["name"]), "cases": 0, "passed": 0, "failed": [],
                "skipped": [], "worst": {}})
            entry["cases"] += 1
            if case.get("failures"):
                entry["failed"].append(full)
            elif case.get("result") == "SKIPPED":  # not a pass
                entry["skipped"].append(full)
            else:
                entry["passed"] += 1
            for key, v in metrics.get(full, {}).items():
                w = entry["worst"]
                if key not in w or not (v <= w[key]):
                    w[key] = v
    ops = sorted(ops.values(), key=lambda e: e["op"].lower())
    total = {"cases": sum(e["cases"] for e in ops), "passed": sum(e["passed"] for e in ops)}
    return {"device": device, "ops": ops, "total": total}


def format_number(v):
    return "-" if v is None else f"{v:.2e}"


def table(report):
    lines = [f"device: {report['device'] or '(not opened)'}",
             "| op | cases | passed | worst max_abs | worst max_rel | worst NMSE |",
             "|---|---|---|---|---|---|"]
    for e in report["ops"]:
        w = e["worst"]
        lines.append(f"| {e['op']} | {e['cases']} | {e['passed']} | "
                     f"{format_number(w.get('max_abs'))} | {format_number(w.get('max_rel'))} | "
                     f"{format_number(w.get('nmse'))} |")
    t = report["total"]
    lines.append(f"| all | {t['cases']} | {t['passed']} | | | |")
    for e in report["ops"]:
        lines += [f"FAILED {name}" for name in e["failed"]]
        lines += [f"SKIPPED {name}" for name in e["skipped"]]
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--binary", default=DEFAULT_BINARY, help="the conformance test binary")
    p.add_argument("--json", help="also write the report here")
    p.add_argument("gtest_args", nargs="*", help="after --: arguments for the binary")
    args = p.parse_args(argv)
    if not os.path.isfile(args.binary):
        print(f"conformance_report: {args.binary}: no such binary (build the tests first)",
              file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        out_json = os.path.join(tmp, "gtest.json")
        r = subprocess.run([args.binary, f"--gtest_output=json:{out_json}", *args.gtest_args],
                           capture_output=True, text=True)
        results = None
        if os.path.exists(out_json):
            with open(out_json, encoding="utf-8") as f:
                results = json.load(f)
    report = parse(r.stdout, results or {})
    report["binary"] = args.binary
    report["exit_status"] = r.returncode
    ran = report["total"]["cases"] > 0
    if not ran:
        # The run stopped before any case (an unknown PVN3D_DEVICE, a missing layer): say why, once.
        why = [line for line in (r.stdout + r.stderr).splitlines()
               if "Failure" in line or "cannot" in line or "error" in line.lower()]
        report["error"] = "\n".join(why) or f"the binary exited with {r.returncode} and ran no case"
        print(f"conformance_report: no case ran:\n{report['error']}", file=sys.stderr)
    print(table(report))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(report, f, indent=2)
            f.write("\n")
        print(f"wrote {args.json}")
    ok = ran and r.returncode == 0 and report["total"]["passed"] == report["total"]["cases"]
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
