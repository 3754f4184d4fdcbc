#!/usr/bin/env python3
"""Hostile sweep of the `vorocosm` binary: absurd options, malformed files, output faults,
signals, degenerate answers — over every subcommand.

Each case states what a demanding user expects (a clean error: exit 2 and one short stderr line;
or success; or either) and, where it matters, which files must not be left behind and what the
answer must not be (a 0.0 mean, a null, an infinite z). Every run is classified:

  pass         as expected
  panic        "panicked" on stderr or exit 101
  abort        killed by a signal it did not receive from the sweep (SIGABRT, SIGSEGV, ...)
  timeout      did not finish within the case's time limit (default 20 s)
  multiline    a failed run printed more than one stderr line
  longmsg      a stderr line longer than 300 characters
  leftover     a failed or interrupted run left an output file (or a temporary file) behind
  exit         an unexpected exit status (e.g. 0 where an error was due, 1 instead of 2)
  wrong        the answer is silently wrong or empty (checked per case)

Runs are limited to 4 GiB of address space (RLIMIT_AS) so that a run that tries to fill the
machine fails fast instead of hurting the other users of a shared machine.

Usage:  python3 scripts/hostile_cli.py [--bin target/release/vorocosm] [--legacy] [-v] [-k WORD]
        --legacy maps the new flag names back to the ones of the original CLI (for a
        before/after comparison on an old binary). Prints one line per failing case and the
        counts per class; exit status 0 when every case passes.
"""
import argparse
import json
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

AS_LIMIT = 4 << 30
WORKDIR = [None]  # the sweep's temporary folder (also the children's working directory)

# New flag name -> legacy flag name (only for --legacy runs against the original binary).
LEGACY = {
    "--hubble-h": "--h",
    "--shape-c": "--c",
    "--exponent-a": "--a",
    "--shape-k": "--k",
    "--abs-mag-sun": "--msun",
    "--abs-mag-star": "--mstar",
    "--abs-mag-bright": "--m-min",
    "--abs-mag-faint": "--m-max",
    "--order": None,  # handled in legacy_argv
    "--upper": "--a",
    "--lower": "--b",
}


def legacy_argv(argv):
    if argv and argv[0] in ("lf", "mesh", "stereology"):
        argv = [x for x in argv if x != "--summary"]
    out = []
    sub = argv[0] if argv else ""
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--order":
            m, n = argv[i + 1].split(",")
            out += ["--m", m, "--n", n]
            i += 2
            continue
        if a in ("--mag-bright", "--mag-faint") and len(argv) > 1 and argv[1] in ("nz", "nz-figure"):
            out.append({"--mag-bright": "--mag-min", "--mag-faint": "--mag-max"}[a])
        elif a == "--out-dir":
            out.append("--out")
        elif a == "--figure" and len(argv) > 1:
            stem = argv[i + 1].rsplit(".", 1)[0]
            out += ["--out-png", stem + ".png", "--out-svg", stem + ".svg"]
            i += 2
            continue
        elif a in LEGACY and LEGACY[a]:
            out.append(LEGACY[a])
        else:
            out.append(a)
        i += 1
    return out


class Case:
    def __init__(self, cls, argv, expect="err", stdout="capture", no_files=(), files=(),
                 check=None, timeout=20, sig=None, sig_after=2.0, stdin=None, setup=None,
                 unchanged=()):
        self.cls = cls
        self.argv = argv
        self.expect = expect  # "err", "ok", "any", "pipe"
        self.stdout = stdout  # "capture", "full", "closed"
        self.no_files = list(no_files)  # must not exist after a failure / interruption
        self.files = list(files)  # must exist after success
        self.check = check  # f(rc, out, err) -> None | str
        self.timeout = timeout
        self.sig = sig
        self.sig_after = sig_after
        self.stdin = stdin
        self.setup = setup
        self.unchanged = list(unchanged)  # files whose content must not change

    def name(self):
        s = " ".join(self.argv)
        if self.stdout == "full":
            s += " > /dev/full"
        elif self.stdout == "closed":
            s += " | true"
        if self.sig:
            s += f" (signal {self.sig.name} after {self.sig_after} s)"
        return s


def limit():
    resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))


def run_case(binary, c, legacy):
    argv = legacy_argv(c.argv) if legacy else c.argv
    for f in c.no_files:
        if os.path.isdir(f):
            shutil.rmtree(f)
        elif os.path.exists(f):
            os.remove(f)
    if c.setup:
        c.setup()
    before = {f: open(f, "rb").read() for f in c.unchanged if os.path.exists(f)}
    watch_dirs = {os.path.dirname(os.path.abspath(f)) for f in c.no_files + c.files}
    listing_before = {d: set(os.listdir(d)) for d in watch_dirs if os.path.isdir(d)}
    stdout_arg = subprocess.PIPE
    closer = None
    if c.stdout == "full":
        stdout_arg = open("/dev/full", "wb")
    elif c.stdout == "closed":
        r, w = os.pipe()
        os.close(r)
        stdout_arg = w
        closer = w
    t0 = time.time()
    p = subprocess.Popen([binary] + argv, cwd=WORKDIR[0], stdin=subprocess.PIPE if c.stdin is not None else subprocess.DEVNULL,
                         stdout=stdout_arg, stderr=subprocess.PIPE, preexec_fn=limit)
    if closer is not None:
        os.close(closer)
    timed_out = False
    try:
        if c.sig:
            try:
                p.wait(timeout=c.sig_after)
            except subprocess.TimeoutExpired:
                p.send_signal(c.sig)
        out, err = p.communicate(input=c.stdin, timeout=c.timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        timed_out = True
    dt = time.time() - t0
    if c.stdout == "full":
        stdout_arg.close()
    out = out or b""
    err = err.decode("utf-8", "replace")
    rc = p.returncode
    lines = [l for l in err.splitlines() if l.strip()]
    problems = []
    if timed_out:
        problems.append("timeout")
    elif "panicked" in err or rc == 101:
        problems.append("panic")
    elif rc < 0 and not (c.sig and -rc == c.sig.value):
        problems.append("abort")
    elif "memory allocation of" in err:
        problems.append("abort")
    ok = rc == 0
    if not timed_out and not problems:
        if c.sig:
            if rc not in (128 + c.sig.value, -c.sig.value) and not ok:
                problems.append("exit")
        elif c.expect == "pipe":
            if rc not in (0, 141):
                problems.append("exit")
            if lines:
                problems.append("multiline")
        elif c.expect == "err":
            if rc != 2:
                problems.append("exit")
        elif c.expect == "ok":
            if rc != 0:
                problems.append("exit")
        elif c.expect == "any":
            if rc not in (0, 2):
                problems.append("exit")
        if rc != 0 and c.expect != "pipe" and len(lines) > 1:
            problems.append("multiline")
        if any(len(l) > 300 for l in lines):
            problems.append("longmsg")
        if c.check and not problems:
            try:
                msg = c.check(rc, out, err)
            except Exception as e:  # a check that cannot parse the output counts as wrong
                msg = f"check failed: {e!r}"
            if msg:
                problems.append("wrong")
                lines = [msg] + lines
    failed_run = rc != 0 or timed_out or c.sig is not None
    if failed_run:
        left = [f for f in c.no_files if os.path.exists(f) and not f.startswith("/dev/")]
        for d, names in listing_before.items():
            if os.path.isdir(d):
                new = set(os.listdir(d)) - names
                left += [os.path.join(d, n) for n in new if os.path.join(d, n) not in left]
        if left:
            problems.append("leftover")
            lines = [f"left behind: {', '.join(sorted(left))}"] + lines
    else:
        missing = [f for f in c.files if not os.path.exists(f)]
        if missing:
            problems.append("wrong")
            lines = [f"missing output: {missing}"] + lines
    for f, data in before.items():
        if not os.path.exists(f) or open(f, "rb").read() != data:
            problems.append("wrong")
            lines = [f"input {f} was modified"] + lines
    return problems, rc, dt, lines


def js(out):
    return json.loads(out.decode())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/vorocosm")
    ap.add_argument("--legacy", action="store_true")
    ap.add_argument("-v", action="store_true")
    ap.add_argument("-k", default=None, help="only cases whose command line contains this")
    a = ap.parse_args()
    binary = os.path.abspath(a.bin)
    work = tempfile.mkdtemp(prefix="vorocosm-hostile-")
    WORKDIR[0] = work
    W = lambda n: os.path.join(work, n)

    # ---- fixtures
    rnd = random.Random(7)
    with open(W("seeds.csv"), "w") as f:
        f.write("x,y,z\n")
        for _ in range(200):
            f.write(f"{rnd.random()},{rnd.random()},{rnd.random()}\n")
    with open(W("random.bin"), "wb") as f:
        f.write(bytes(rnd.randrange(256) for _ in range(4096)))
    with open(W("cr_only.csv"), "wb") as f:
        f.write(b"x,y,z\r" + b"0.5,0.5,0.5\r" * 200000)
    with open(W("bom.csv"), "wb") as f:
        f.write(b"\xef\xbb\xbfx,y,z\n0.1,0.2,0.3\n0.7,0.6,0.5\n0.4,0.9,0.2\n")
    with open(W("empty.csv"), "w"):
        pass
    with open(W("header_only.csv"), "w") as f:
        f.write("x,y,z\n")
    with open(W("dup.csv"), "w") as f:
        f.write("x,y,z\n0.5,0.5,0.5\n0.5,0.5,0.5\n0.1,0.1,0.1\n")
    with open(W("nan.csv"), "w") as f:
        f.write("x,y,z\nnan,0.5,0.5\n0.1,0.1,0.1\n")
    with open(W("long_line.csv"), "w") as f:
        f.write("x,y,z\n" + "9" * 100000 + ",1,1\n")
    # Strongly clustered seeds: 40 clusters of 500 seeds with sigma 1e-5 (summary accuracy).
    with open(W("clustered.csv"), "w") as f:
        f.write("x,y,z\n")
        for _ in range(40):
            c = [rnd.uniform(0.1, 0.9) for _ in range(3)]
            for _ in range(500):
                f.write(",".join(repr(min(max(ci + rnd.gauss(0, 1e-5), 0.0), 1.0)) for ci in c) + "\n")
    with open(W("data.csv"), "w") as f:
        f.write("v\n")
        for _ in range(2000):
            f.write(f"{rnd.gammavariate(5, 0.2)}\n")
    with open(W("tiny.csv"), "w") as f:
        f.write("v\n")
        for _ in range(2000):
            f.write(f"{rnd.gammavariate(5, 0.2) * 1e-300!r}\n")
    with open(W("huge.csv"), "w") as f:
        f.write("v\n")
        for _ in range(2000):
            f.write(f"{rnd.gammavariate(5, 0.2) * 1e300!r}\n")
    with open(W("const.csv"), "w") as f:
        f.write("v\n" + "1.5\n" * 100)
    # A galaxy catalogue for corr: 3000 uniform points in [0, 10)^3.
    with open(W("gal.csv"), "w") as f:
        f.write("x,y,z\n")
        for _ in range(3000):
            f.write(",".join(repr(10 * rnd.random()) for _ in range(3)) + "\n")
    for name, cfg in [("cfg_array.json", [1, 2]), ("cfg_unknown.json", {"sedd": 1}),
                      ("cfg_batches.json", {"statistics_seeds": 1000, "batches": 5000, "validate_seeds": 100,
                                            "section_seeds": 500, "section_triples": 1, "mesh_seeds": 20}),
                      ("cfg_huge.json", {"statistics_seeds": 10 ** 12}),
                      ("cfg_huge2.json", {"validate_seeds": 10 ** 10}),
                      ("cfg_huge3.json", {"section_triples": 10 ** 9}),
                      ("cfg_huge4.json", {"lattice_per_side": 100000}),
                      ("cfg_huge5.json", {"mesh_seeds": 10 ** 9}),
                      ("cfg_late.json", {"section_seeds": 1}),
                      ("cfg_neg.json", {"seed": -1}),
                      ("cfg_float.json", {"batches": 2.5})]:
        with open(W(name), "w") as f:
            json.dump(cfg, f)
    fits = os.path.abspath("../shared/data/sdss-dr7-vollim.fits")
    have_fits = os.path.exists(fits)

    # A tiny full file system for ENOSPC (root only; skipped otherwise).
    full = W("fullfs")
    os.mkdir(full)
    have_full = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", full],
                               capture_output=True).returncode == 0

    P = ["--poisson", "1000"]
    cases = []
    add = lambda *x, **k: cases.append(Case(*x, **k))

    def no_nulls(rc, out, err):
        if rc != 0:
            return None
        j = js(out)
        for k in ("z_complete", "z_empty", "z_pos_max_numeric", "z_pos_max_analytic", "n_max"):
            if k in j and j[k] is None:
                return f"{k} is null"
        return None

    def no_zero_means(rc, out, err):
        if rc != 0:
            return None
        j = js(out)
        for k in ("mean_volume", "mean_faces", "mean_area", "mean_vertices"):
            if k in j and j[k] == 0.0:
                return f"{k} = 0.0 for an empty selection"
        return None

    # ---- 1. sizes checked before allocating
    for sub, extra in [("cells", ["--summary"]), ("section", ["--triples", "1", "--summary"]),
                       ("mesh", ["--format", "vtk", "--out", W("m.vtk")]),
                       ("stereology", ["--out-dir", W("st")])]:
        for n in ["5000000000", "18446744073709551615", "18446744073709551616", "1000000000",
                  "-5", "0", "1", "1.5", "abc"]:
            add("sizes", [sub, "--poisson", n] + extra, no_files=[W("m.vtk"), W("st")])
        for k in ["1290", "3000000", "100000000000000", "-4"]:
            add("sizes", [sub, "--lattice", "sc", "--per-side", k] + extra, no_files=[W("m.vtk"), W("st")])
        add("sizes", [sub, "--lattice", "fcc", "--per-side", "900"] + extra, no_files=[W("m.vtk"), W("st")])
    for t in ["9223372036854775808", "1000000000", "-1", "0"]:
        add("sizes", ["section"] + P + ["--triples", t, "--summary"])
        add("sizes", ["stereology"] + P + ["--triples", t, "--out-dir", W("st")], no_files=[W("st")])
    add("sizes", ["mesh", "--poisson", "60000000", "--format", "vtu", "--out", W("m.vtu")], no_files=[W("m.vtu")])
    add("sizes", ["cells", "--poisson", "1e3", "--summary"], expect="ok")
    add("sizes", ["cells", "--poisson", "2", "--summary"], expect="ok")
    NZ = ["lf", "nz", "--lf", "schechter", "--mag-bright", "15", "--mag-faint", "16"]
    for pts in ["1000000000000", "-1", "0", "1e12"]:
        add("sizes", NZ + ["--points", pts, "--summary"])
        add("sizes", ["lf", "completeness", "--mag-limit", "19", "--points", pts, "--summary"])
        add("sizes", ["lf", "nz-figure", "--mag-bright", "15", "--mag-faint", "16", "--points", pts,
                      "--figure", W("f.png")], no_files=[W("f.png"), W("f.svg")])
    if have_fits:
        for b in ["1000000000000", "0", "-3"]:
            add("sizes", ["lf", "sample-nz", "--data", fits, "--bins", b, "--summary"])
    for b in ["1000000000000", "0", "-2", "10000001"]:
        add("sizes", ["fit", "--data", W("data.csv"), "--column", "v", "--bins", b])
    add("sizes", ["meijer-g", "--order", "1000000000,0", "--lower", "1", "--at", "1"])
    for f in ["cfg_huge.json", "cfg_huge2.json", "cfg_huge3.json", "cfg_huge4.json", "cfg_huge5.json"]:
        add("sizes", ["reproduce", "--config", W(f), "--out-dir", W("rep")], no_files=[W("rep")], timeout=30)
    for th in ["-2", "0", "abc"]:
        add("sizes", ["cells"] + P + ["--threads", th, "--summary"])
    add("sizes", ["cells"] + P + ["--seed", "-1", "--summary"])

    # ---- 2. output errors are errors (stdout full / closed), every subcommand
    CU = ["curve", "kiang-pdf", "--param", "c=3.31", "--at", "1"]
    MG = ["meijer-g", "--order", "1,0", "--lower", "0", "--at", "1"]
    FIT = ["fit", "--data", W("data.csv"), "--column", "v"]
    stdout_cmds = [
        ["cells", "--poisson", "20000", "--summary"],
        ["cells"] + P + ["--out", "-"],
        ["section"] + P + ["--triples", "1", "--summary"],
        ["section"] + P + ["--triples", "1", "--out", "-"],
        ["mesh"] + P + ["--format", "vtk", "--out", W("m2.vtk"), "--summary"],
        ["mesh"] + P + ["--format", "obj", "--out", "-"],
        ["stereology", "--poisson", "3000", "--out-dir", W("st2"), "--summary"],
        NZ + ["--summary"], NZ + ["--out", "-"],
        ["lf", "completeness", "--mag-limit", "19", "--summary"],
        ["lf", "nz-figure", "--mag-bright", "15", "--mag-faint", "16", "--figure", W("f2.png"), "--summary"],
        ["curve", "--list"], CU, MG, FIT,
        ["reproduce", "--print-config"],
        ["--help"], ["--version"], ["cells", "--help"],
    ]
    if have_fits:
        stdout_cmds.append(["lf", "sample-nz", "--data", fits, "--summary"])
    for cmd in stdout_cmds:
        exp = "ok" if cmd[-1] in ("--help", "--version") else "err"
        add("stdout", cmd, stdout="full", expect="err")
        add("stdout", cmd, stdout="closed", expect="pipe")

    # ---- 3. output files: full disk, unwritable places, atomic outputs
    add("files", ["cells"] + P + ["--out", "/dev/full"])
    add("files", ["cells"] + P + ["--out", W("c1.csv"), "--faces", "/dev/full"], no_files=[W("c1.csv")])
    add("files", ["section"] + P + ["--triples", "1", "--out", "/dev/full"])
    add("files", ["section"] + P + ["--triples", "1", "--out", W("s1.csv"), "--polygons", "/dev/full"],
        no_files=[W("s1.csv")])
    for fmt in ["vtk", "vtu", "ply", "obj"]:
        add("files", ["mesh"] + P + ["--format", fmt, "--out", "/dev/full"])
    add("files", NZ + ["--out", "/dev/full"])
    add("files", ["lf", "completeness", "--mag-limit", "19", "--out", "/dev/full"])
    add("files", ["cells"] + P + ["--out", W("nodir/c.csv")])
    add("files", ["stereology", "--poisson", "3000", "--out-dir", "/dev/full"])
    add("files", ["reproduce", "--out-dir", "/dev/full"])
    if have_full:
        F = lambda n: os.path.join(full, n)
        add("files", ["cells", "--poisson", "20000", "--out", F("c.csv")], no_files=[F("c.csv")])
        add("files", ["cells", "--poisson", "20000", "--faces", F("f.csv")], no_files=[F("f.csv")])
        add("files", ["section", "--poisson", "20000", "--triples", "3", "--out", F("s.csv"), "--polygons",
                      F("p.csv")], no_files=[F("s.csv"), F("p.csv")])
        for fmt in ["vtk", "vtu", "ply", "obj"]:
            add("files", ["mesh", "--poisson", "3000", "--format", fmt, "--out", F("m." + fmt)], no_files=[F("m." + fmt)])
        add("files", NZ + ["--points", "100000", "--out", F("nz.csv")], no_files=[F("nz.csv")])
        add("files", ["stereology", "--poisson", "20000", "--out-dir", F("st")], no_files=[F("st")])
        add("files", ["reproduce", "--config", W("cfg_late.json"), "--out-dir", F("rep")], no_files=[F("rep")], timeout=60)
        add("files", ["lf", "nz-figure", "--mag-bright", "15", "--mag-faint", "16", "--figure", F("f.png")],
            no_files=[F("f.png"), F("f.svg")])
    # Same path twice, output = input.
    add("files", ["cells"] + P + ["--out", W("x.csv"), "--faces", W("x.csv")], no_files=[W("x.csv")])
    add("files", ["cells"] + P + ["--out", W("x.csv"), "--faces", os.path.join(work, ".", "x.csv")],
        no_files=[W("x.csv")])
    add("files", ["section"] + P + ["--triples", "1", "--out", W("y.csv"), "--polygons", W("y.csv")],
        no_files=[W("y.csv")])
    add("files", ["cells", "--seeds", W("seeds.csv"), "--side", "1", "--out", W("seeds.csv")],
        unchanged=[W("seeds.csv")])
    add("files", ["mesh", "--seeds", W("seeds.csv"), "--side", "1", "--format", "vtk", "--out", W("seeds.csv")],
        unchanged=[W("seeds.csv")])
    if have_fits:
        # Never the shared file itself: a copy (the case checks that output = input is refused).
        shutil.copy(fits, W("copy.fits"))
        add("files", ["lf", "sample-nz", "--data", W("copy.fits"), "--out", W("copy.fits")],
            unchanged=[W("copy.fits")])

    # ---- 4. signals: unfinished outputs removed, exit 128 + signal
    for sig in (signal.SIGINT, signal.SIGTERM):
        add("signal", ["cells", "--poisson", "3000000", "--out", W("big.csv"), "--faces", W("bigf.csv")], sig=sig,
            no_files=[W("big.csv"), W("bigf.csv")], timeout=30, sig_after=3.0)
        add("signal", ["mesh", "--poisson", "400000", "--format", "vtu", "--out", W("big.vtu")], sig=sig,
            no_files=[W("big.vtu")], timeout=30, sig_after=3.0)
        add("signal", ["stereology", "--poisson", "600000", "--out-dir", W("stsig")], sig=sig,
            no_files=[W("stsig")], timeout=30, sig_after=3.0)
        add("signal", ["reproduce", "--out-dir", W("repsig")], sig=sig, no_files=[W("repsig")], timeout=30,
            sig_after=3.0)

    # ---- 5. no silent empty or infinite answers
    add("silent", ["cells"] + P + ["--amplify", "1e6", "--summary"], expect="any", check=no_zero_means)
    add("silent", ["section"] + P + ["--amplify", "1e6", "--triples", "1", "--summary"], expect="any",
        check=no_zero_means)
    add("silent", ["stereology"] + P + ["--amplify", "1e6", "--out-dir", W("st3")], no_files=[W("st3")])
    for ml in ["1e300", "-1e300", "100", "-100"]:
        add("silent", ["lf", "completeness", "--mag-limit", ml, "--summary"], expect="any", check=no_nulls)
    add("silent", NZ[:3] + ["--mag-bright", "1e300", "--mag-faint", "1e301", "--summary"], expect="any",
        check=no_nulls)
    add("silent", NZ + ["--hubble-h", "1e-300", "--summary"], expect="any", check=no_nulls)

    def finite_z(rc, out, err):
        if rc != 0:
            return None
        rep = json.load(open(W("rep_b/summary.json")))
        s = json.dumps(rep)
        if "Infinity" in s or "NaN" in s or "inf" in s.lower().split('"z"')[-1][:10]:
            return "infinite z / zero standard error in summary.json"
        return None

    add("silent", ["reproduce", "--config", W("cfg_batches.json"), "--out-dir", W("rep_b")], no_files=[W("rep_b")],
        check=finite_z, timeout=60)

    def finite_fit(rc, out, err):
        if rc != 0:
            return "fit refused"
        j = js(out)
        for m in j["models"]:
            if m.get("chi2") is None and "warning" not in err:
                return f"chi2 null for {m['model']} without a warning"
        return None

    add("silent", FIT[:2] + [W("tiny.csv"), "--column", "v"], expect="ok", check=finite_fit)
    add("silent", FIT[:2] + [W("huge.csv"), "--column", "v"], expect="ok", check=finite_fit)
    add("silent", FIT[:2] + [W("const.csv"), "--column", "v"])

    def value_is(v, tol):
        def f(rc, out, err):
            got = js(out)["points"][0]["value"]
            return None if got is not None and abs(got - v) <= tol else f"value {got}, expected {v}"
        return f

    add("silent", ["curve", "pvt-section-radius-df", "--param", "b=2.29", "--at", "100"], expect="ok",
        check=value_is(1.0, 1e-12))
    add("silent", ["curve", "pvt-section-radius-sf", "--param", "b=2.29", "--at", "100"], expect="ok",
        check=value_is(0.0, 1e-12))
    add("silent", ["curve", "pvt-section-area-df", "--at", "1e6"], expect="ok", check=value_is(1.0, 1e-12))
    add("silent", ["curve", "npvt-section-radius-df", "--at", "1e3"], expect="ok", check=value_is(1.0, 1e-12))
    names = json.loads(subprocess.run([binary, "curve", "--list"], capture_output=True).stdout or b"[]")

    def in_range(rc, out, err):
        if rc != 0:
            return None
        for p in js(out)["points"]:
            v = p["value"]
            if v is None or v != v or v < 0:
                return f"value {v} at x = {p['x']}"
        return None

    for nm in names:
        for x in ["0", "1e-300", "1e300", "-1", "50"]:
            add("silent", ["curve", nm, "--at", x], expect="any", check=in_range)
    # total_area_all: every polygon of the plane (total_area counts interior polygons only).
    for pl in ["1e300,0,0,5e299", "1e-300,0,0,5e-301", "1e-160,0,0,5e-161"]:
        add("silent", ["section", "--poisson", "200", "--plane", pl, "--summary"], expect="ok",
            check=lambda rc, o, e: None if abs(js(o)["total_area_all"] - 1) < 1e-9
            else f"total_area_all {js(o)['total_area_all']}")

    def accurate(rc, out, err):
        j = js(out)
        return None if abs(j["volume_sum"] - 1.0) <= 1e-12 else f"volume_sum - 1 = {j['volume_sum'] - 1:.3e}"

    add("silent", ["cells", "--seeds", W("clustered.csv"), "--side", "1", "--summary"], expect="ok",
        check=accurate, timeout=60)

    # ---- 6. bounded options
    add("bounded", ["cells"] + P + ["--threads", "20000", "--summary"], expect="ok", timeout=20)
    add("bounded", ["stereology", "--poisson", "3000", "--bins", "10000000", "--out-dir", W("st4")], expect="any",
        no_files=[W("st4")], timeout=20)
    add("bounded", NZ + ["--points", "10000000", "--summary"], expect="any", timeout=20)
    add("bounded", ["lf", "completeness", "--mag-limit", "19", "--points", "10000000", "--summary"], expect="any",
        timeout=20)
    add("bounded", ["fit", "--data", W("data.csv"), "--column", "v", "--bins", "1000000"], expect="any", timeout=20)
    add("bounded", ["section", "--poisson", "1000", "--triples", "100000", "--summary"], expect="any", timeout=20)

    # ---- 7. clear, bounded messages
    for argv in [[], ["cells", "--bogus"], ["cells", "--poisson"], ["nosuch"], ["cells", "--side", "x"],
                 ["curve"], ["lf"], ["lf", "nz"], ["meijer-g", "--at", "1"], ["cells", "--poisson", "10",
                                                                                 "--seeds", W("seeds.csv")]]:
        add("message", argv)
    add("message", ["cells", "--poisson", "100", "--side", "1e-39", "--summary"],
        check=lambda rc, o, e: "blames a seed the user never gave" if "seed " in e and "--side" not in e else None)
    add("message", ["cells", "--lattice", "sc", "--per-side", "4", "--side", "1e-39", "--summary"], expect="any",
        check=lambda rc, o, e: "blames a seed the user never gave" if "seed " in e and "--side" not in e else None)
    add("message", ["cells", "--poisson", "100", "--side", "1e60", "--summary"])
    add("message", ["cells", "--poisson", "100", "--box", "0,0,0,1,1,nan", "--summary"])
    add("message", ["cells", "--poisson", "100", "--amplify", "0.5", "--summary"])
    for f in ["random.bin", "cr_only.csv", "empty.csv", "header_only.csv", "dup.csv", "nan.csv", "long_line.csv",
              "nosuchfile.csv"]:
        add("message", ["cells", "--seeds", W(f), "--side", "1", "--summary"])
        add("message", ["fit", "--data", W(f), "--column", "v"])
    add("message", ["cells", "--seeds", work, "--side", "1", "--summary"])
    add("message", ["cells", "--seeds", W("bom.csv"), "--side", "1", "--summary"], expect="ok")
    for f in ["cfg_array.json", "cfg_unknown.json", "cfg_neg.json", "cfg_float.json", "random.bin"]:
        add("message", ["reproduce", "--config", W(f), "--out-dir", W("rep2")], no_files=[W("rep2")])
    add("message", ["reproduce", "--config", W("cfg_late.json"), "--out-dir", W("rep3")], no_files=[W("rep3")],
        timeout=60)
    add("message", ["curve", "nosuch", "--at", "1"])
    add("message", ["curve", "kiang-pdf", "--param", "c", "--at", "1"])
    add("message", ["curve", "kiang-pdf", "--at", "1,,x"])
    add("message", ["meijer-g", "--order", "5,0", "--lower", "1", "--at", "1"])
    add("message", ["mesh"] + P + ["--format", "stl", "--out", W("m.stl")], no_files=[W("m.stl")])
    add("message", ["mesh"] + P + ["--format", "vtk", "--select", "box:1,1,1,0,0,0", "--out", W("m3.vtk")],
        no_files=[W("m3.vtk")])
    if have_fits:
        add("message", ["lf", "sample-nz", "--data", W("random.bin"), "--summary"])
    add("message", ["lf", "sample-nz", "--data", W("nosuch.fits"), "--summary"])

    # ---- 8. catalog, lattice and corr (the sub-commands added after the sweep was written):
    # huge counts refused before allocating (they aborted before), bad values, output faults.
    CAT = ["catalog", "--poisson", "1000", "--side", "10"]
    LAT = ["lattice", "--poisson", "1000", "--side", "10", "--pixels", "40"]
    COR = ["corr", "--data", W("gal.csv"), "--side", "10", "--rmin", "0.1", "--rmax", "2", "--nbins", "5"]
    for extra in (["--galaxies", "1e12"], ["--density", "1e12"], ["--galaxies", "-5"], ["--density", "nan"],
                  ["--density", "1", "--thick", "-1"], ["--density", "1", "--radio", "0"],
                  ["--density", "1", "--survey", "nosuch"], ["--density", "1", "--observer", "nan,1,1"],
                  ["--max-memory", "120M", "--galaxies", "2e6", "--select", "paper", "--lf", "schechter",
                   "--mag-max", "20", "--target", "10"]):
        add("sizes", CAT + extra + ["--out", W("cat.csv")], no_files=[W("cat.csv")])
    for extra in (["--triples", "1000000000", "--compare", "--summary"], ["--pixels", "1e12", "--summary"],
                  ["--pixels", "1", "--summary"], ["--pixels", "nan", "--summary"],
                  ["--pixels", "100000", "--summary"], ["--sphere", "5,5,5,-1", "--compare", "--summary"],
                  ["--plane", "0,0,0,1", "--compare", "--summary"], ["--galaxies", "10", "--summary"]):
        add("sizes", LAT[:-1] + (extra if extra[0] == "--pixels" else ["40"] + extra))
    # more slice galaxies than face pixels: refused, not a silently smaller sample
    add("sizes", LAT + ["--slice", "0,75,3", "--galaxies", "1e7", "--faces-out", W("slice.csv"), "--summary"],
        no_files=[W("slice.csv")])
    for extra in (["--random-factor", "1e9"], ["--random-factor", "2", "--jackknife", "100000"],
                  ["--random-factor", "0"], ["--random-factor", "nan"]):
        add("sizes", COR + extra + ["--out", W("xi.csv")], no_files=[W("xi.csv")])
    add("sizes", COR[:-1] + ["1000000000", "--random-factor", "2", "--out", W("xi.csv")], no_files=[W("xi.csv")])
    add("sizes", ["corr", "--data", W("gal.csv"), "--side", "10", "--periodic", "--rmin", "0.1", "--rmax", "6",
                  "--nbins", "5", "--summary"])
    for f in ["random.bin", "empty.csv", "header_only.csv", "nan.csv", "nosuchfile.csv"]:
        add("message", ["corr", "--data", W(f), "--side", "10", "--rmin", "0.1", "--rmax", "2", "--nbins", "5",
                        "--random-factor", "2", "--summary"])
        add("message", CAT[:1] + ["--seeds", W(f), "--side", "1", "--density", "1", "--summary"])
    for cmd in (CAT + ["--density", "1", "--summary"], CAT + ["--density", "1", "--out", "-"],
                LAT + ["--summary"], COR + ["--random-factor", "2", "--summary"],
                COR + ["--random-factor", "2", "--out", "-"]):
        add("stdout", cmd, stdout="full", expect="err")
        add("stdout", cmd, stdout="closed", expect="pipe")
    add("files", CAT + ["--density", "1", "--out", "/dev/full"])
    add("files", CAT + ["--density", "1", "--out", W("nodir/cat.csv")])
    add("files", LAT + ["--out-dir", "/dev/full"])
    add("files", LAT + ["--faces-out", "/dev/full"])
    add("files", COR + ["--random-factor", "2", "--out", "/dev/full"])
    if have_full:
        F = lambda n: os.path.join(full, n)
        add("files", CAT[:2] + ["20000", "--side", "20", "--density", "3", "--out", F("cat.csv")],
            no_files=[F("cat.csv")])
        add("files", LAT[:2] + ["20000", "--side", "10", "--pixels", "100", "--faces-out", F("lat.csv"),
                                "--out-dir", F("lat")], no_files=[F("lat.csv"), F("lat")])
        add("files", COR[:-1] + ["2000", "--random-factor", "2", "--out", F("xi.csv")], no_files=[F("xi.csv")])
    for sig in (signal.SIGINT, signal.SIGTERM):
        add("signal", CAT[:2] + ["300000", "--side", "60", "--density", "3", "--out", W("catsig.csv")], sig=sig,
            no_files=[W("catsig.csv")], timeout=30, sig_after=2.0)

    if a.k:
        cases = [c for c in cases if a.k in c.name()]
    counts = {}
    failing = []
    t_all = time.time()
    for c in cases:
        problems, rc, dt, lines = run_case(binary, c, a.legacy)
        key = problems[0] if problems else "pass"
        counts.setdefault(c.cls, {}).setdefault(key, 0)
        counts[c.cls][key] += 1
        if problems:
            failing.append(c)
            first = lines[0][:200] if lines else ""
            print(f"[{','.join(problems)}] rc={rc} {dt:.1f}s  {c.name()[:160]}\n      {first}")
        elif a.v:
            print(f"[pass] rc={rc} {dt:.1f}s  {c.name()[:160]}")
    if have_full:
        subprocess.run(["umount", full])
    shutil.rmtree(work, ignore_errors=True)
    total = {}
    print(f"\n{len(cases)} cases in {time.time() - t_all:.0f} s")
    for cls, d in counts.items():
        print(f"  {cls:8s} " + ", ".join(f"{k} {v}" for k, v in sorted(d.items())))
        for k, v in d.items():
            total[k] = total.get(k, 0) + v
    print("  total    " + ", ".join(f"{k} {v}" for k, v in sorted(total.items())))
    return 0 if not failing else 1


if __name__ == "__main__":
    sys.exit(main())
