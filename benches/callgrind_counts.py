#!/usr/bin/env python3
"""Instructions per element-increment of railfe's time loop, by callgrind (the counts the
noisy host cannot move; validation/README.md "The engine benchmark" and "Where the time
goes").

    python3 benches/callgrind_counts.py blocks [--bin target/release/railfe] [--family C3D8R]
    python3 benches/callgrind_counts.py deck DECK.inp STEP_TIME_A STEP_TIME_B [--bin ...]

`blocks`: blocks of 2000 elements (C3D8R and C3D8 10 x 10 x 20 bricks of 1 cm, CPS4R 50 x 40
squares, B21 10 cantilevers of 200), 1 thread, run for 50 and 150 increments: the difference
over 100 x 2000 element-increments, so the start-up cancels. `deck`: the first step of DECK
cut to two lengths (its `*Dynamic, Explicit` time period replaced), the difference split
into categories by function (elements per family, nodal loops, contact, output, the rest).
valgrind runs the AVX2 lanes (it has no AVX-512). Needs valgrind; takes minutes per run.
"""
import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile

STEEL = "*Material, name=M\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n"
DT = 1e-7


def step(increments, boundary):
    return ("*Step\n*Dynamic, Explicit, direct user control\n%e, %e\n%s"
            "*Output, history, frequency=100\n*Energy Output\nALLKE\n*End Step\n"
            % (DT, DT * increments, boundary))


def hexes(etype, increments):
    nx, ny, nz, h = 10, 10, 20, 0.01
    nid = lambda i, j, k: 1 + i + (nx + 1) * (j + (ny + 1) * k)
    d = ["*Heading\nblock\n*Node\n"]
    for k in range(nz + 1):
        for j in range(ny + 1):
            for i in range(nx + 1):
                d.append("%d, %e, %e, %e\n" % (nid(i, j, k), h * i, h * j, h * k))
    d.append("*Element, type=%s, elset=ALL\n" % etype)
    e = 1
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                c = [nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k),
                     nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1),
                     nid(i, j + 1, k + 1)]
                d.append("%d, %s\n" % (e, ", ".join(map(str, c))))
                e += 1
    for name, k in (("Z0", 0), ("Z1", nz)):
        d.append("*Nset, nset=%s\n" % name)
        d += ["%d\n" % nid(i, j, k) for j in range(ny + 1) for i in range(nx + 1)]
    d.append("*Solid Section, elset=ALL, material=M\n" + STEEL)
    d.append(step(increments, "*Boundary\nZ0, ENCASTRE\n*Boundary, type=VELOCITY\nZ1, 3, 3, -1.0\n"))
    return "".join(d)


def cps4r(increments):
    nx, ny, h = 50, 40, 0.01
    nid = lambda i, j: 1 + i + (nx + 1) * j
    d = ["*Heading\nplate\n*Node\n"]
    d += ["%d, %e, %e\n" % (nid(i, j), h * i, h * j) for j in range(ny + 1) for i in range(nx + 1)]
    d.append("*Element, type=CPS4R, elset=ALL\n")
    d += ["%d, %d, %d, %d, %d\n" % (1 + i + nx * j, nid(i, j), nid(i + 1, j), nid(i + 1, j + 1),
                                   nid(i, j + 1)) for j in range(ny) for i in range(nx)]
    for name, j in (("Y0", 0), ("Y1", ny)):
        d.append("*Nset, nset=%s\n" % name)
        d += ["%d\n" % nid(i, j) for i in range(nx + 1)]
    d.append("*Solid Section, elset=ALL, material=M\n0.1\n" + STEEL)
    d.append(step(increments, "*Boundary\nY0, 1, 2\n*Boundary, type=VELOCITY\nY1, 2, 2, -1.0\n"))
    return "".join(d)


def b21(increments):
    rows, n, h = 10, 200, 0.005
    nid = lambda r, i: 1 + i + (n + 1) * r
    d = ["*Heading\ncantilevers\n*Node\n"]
    d += ["%d, %e, %e\n" % (nid(r, i), h * i, 0.1 * r) for r in range(rows) for i in range(n + 1)]
    d.append("*Element, type=B21, elset=ALL\n")
    d += ["%d, %d, %d\n" % (1 + i + n * r, nid(r, i), nid(r, i + 1))
          for r in range(rows) for i in range(n)]
    for name, i in (("ROOT", 0), ("TIP", n)):
        d.append("*Nset, nset=%s\n" % name)
        d += ["%d\n" % nid(r, i) for r in range(rows)]
    d.append("*Beam Section, elset=ALL, material=M, section=RECT\n0.02, 0.02\n0., 0., -1.\n" + STEEL)
    d.append(step(increments, "*Boundary\nROOT, ENCASTRE\n*Boundary, type=VELOCITY\nTIP, 2, 2, 1.0\n"))
    return "".join(d)


FAMILIES = {
    "C3D8R": lambda n: hexes("C3D8R", n),
    "C3D8": lambda n: hexes("C3D8", n),
    "CPS4R": cps4r,
    "B21": b21,
}


def callgrind(binary, deck, work):
    """Self instruction counts per function of one 1-thread run of `deck` (inlined code
    counted in the function it was inlined into)."""
    out = os.path.join(work, os.path.basename(deck) + ".cg")
    subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out, binary,
                    "run", deck, "--out", os.path.join(work, "out"), "--threads", "1", "--quiet"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    names, cost, fn, skip = {}, collections.Counter(), None, False
    for line in open(out):
        m = re.match(r"(c?fn)=\((\d+)\)(?: (.*))?", line.rstrip("\n"))
        if m:
            if m.group(3):
                names[m.group(2)] = m.group(3)
            if m.group(1) == "fn":
                fn = names[m.group(2)]
            continue
        if line.startswith("calls="):
            skip = True
            continue
        if line[:1].isdigit() or line[:1] in "+-*":
            if skip:
                skip = False
                continue
            parts = line.split()
            if len(parts) >= 2 and fn:
                cost[fn] += int(parts[1])
    return cost


CATEGORIES = [
    ("elements: C3D8R, C3D8, CPS4R packs", r"lanes::run_|hex8_pack|quad4_pack|yield_lanes|hex8_full|material::"),
    ("elements: B21, B31 beams", r"beam"),
    ("elements: springs, dashpots, masses", r"connector|SpringBlock|DashpotBlock|blocks::point"),
    ("contact", r"railfe::contact"),
    ("output (history, frames, peaks; their copies)", r"output|vtk|zlib|flate|adler|deflate|quick_xml|csv|png|plotters|ab_glyph|fmt|base64|write_all|BufWriter|ttf|memcpy|memmove"),
    ("nodal loops and gather (parallel)", r"call_mut|fold_with|explicit::gather|explicit::advance$"),
    ("nodal, serial: prescribed dofs, rigid bodies, work, loads, ties", r"explicit::|boundary|engine::rigid|element::rigid|loads::|tie::|amplitude|equation"),
    ("elements: block driver, energies, stable increment", r"engine::block|engine::blocks|time_increment|hex8::|quad4::"),
]


def categories(diff):
    cat = collections.Counter()
    for name, v in diff.items():
        label = next((c for c, pat in CATEGORIES if re.search(pat, name)), "the rest")
        cat[label] += v
    return cat


def cut_first_step(deck, period):
    """The deck up to its first step's end, that step's time period set to `period`."""
    text = open(deck).read()
    end = text.index("*End Step\n", text.index("*Step")) + len("*End Step\n")
    return re.sub(r"(\*Dynamic, Explicit[^\n]*\n)[^\n]*", lambda m: m.group(1) + ", %.9e" % period,
                  text[:end], count=1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["blocks", "deck"])
    ap.add_argument("args", nargs="*")
    ap.add_argument("--bin", default="target/release/railfe")
    ap.add_argument("--family", action="append")
    a = ap.parse_args()
    binary = os.path.abspath(a.bin)
    with tempfile.TemporaryDirectory() as work:
        if a.mode == "blocks":
            for fam in a.family or list(FAMILIES):
                total = []
                for n in (50, 150):
                    path = os.path.join(work, "%s_%d.inp" % (fam, n))
                    open(path, "w").write(FAMILIES[fam](n))
                    total.append(sum(callgrind(binary, path, work).values()))
                print("%-6s %5.0f instructions per element-increment"
                      % (fam, (total[1] - total[0]) / (100 * 2000)))
            return
        deck, ta, tb = a.args[0], float(a.args[1]), float(a.args[2])
        runs = []
        for k, t in enumerate((ta, tb)):
            # Beside the deck, so that its *Include paths still resolve.
            path = os.path.join(os.path.dirname(os.path.abspath(deck)), ".callgrind_cut_%d.inp" % k)
            open(path, "w").write(cut_first_step(deck, t))
            try:
                runs.append(callgrind(binary, path, work))
            finally:
                os.remove(path)
        diff = {k: runs[1][k] - runs[0].get(k, 0) for k in runs[1]}
        total = sum(diff.values())
        print("difference of the two windows: %d instructions" % total)
        for label, v in categories(diff).most_common():
            print("  %-66s %5.1f %%" % (label, 100 * v / total))


if __name__ == "__main__":
    sys.exit(main())
