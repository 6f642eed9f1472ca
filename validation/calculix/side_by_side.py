#!/usr/bin/env python3
"""railfe against CalculiX on the same C3D8R steel block, side by side in one run.

The block of the engine benchmark (20 x 20 x 50 C3D8R, 20 000 elements, steel, one end
fixed, the other end pushed by an initial velocity) is written as an ABAQUS deck that both
programs read, with no output requests; each takes its own stable increment (railfe the
element-by-element estimate x 0.9, read back from its summary.json; CalculiX 2.20 its
Courant increment, which it prints and keeps, the last one shortened to end the step).
Each program runs the deck at two step times; the difference of the wall times over the
difference of the element-increments is the cost of one element-increment with the
start-up (reading, set-up, writing) cancelled. Best of --repeat runs each, the programs
interleaved so that a change of the machine's load hits both.

    python3 validation/calculix/side_by_side.py [--repeat 3] [--railfe target/release/railfe]

Needs CalculiX's ccx on PATH (Debian: apt-get install calculix-ccx) and a release build of
railfe (cargo build --release). Prints the CPU (/proc/cpuinfo) and a table; writes its
decks and runs under out/calculix/.
"""
import argparse, math, os, re, shutil, subprocess, sys, time

NX, NY, NZ = 20, 20, 50
H = 0.01          # element edge (m)
E_STEEL, NU, RHO = 2.1e11, 0.3, 7850.0


def deck(period):
    lines = ["*HEADING", f"C3D8R block {NX}x{NY}x{NZ}, {period} s", "*NODE"]
    nid = lambda i, j, k: 1 + i + (NX + 1) * (j + (NY + 1) * k)
    for k in range(NZ + 1):
        for j in range(NY + 1):
            for i in range(NX + 1):
                lines.append(f"{nid(i, j, k)}, {i * H:.6g}, {j * H:.6g}, {k * H:.6g}")
    lines.append("*ELEMENT, TYPE=C3D8R, ELSET=BLOCK")
    e = 0
    for k in range(NZ):
        for j in range(NY):
            for i in range(NX):
                e += 1
                n = [nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k),
                     nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1), nid(i, j + 1, k + 1)]
                lines.append(f"{e}, " + ", ".join(map(str, n)))
    fixed = [nid(i, j, 0) for j in range(NY + 1) for i in range(NX + 1)]
    top = [nid(i, j, NZ) for j in range(NY + 1) for i in range(NX + 1)]
    for name, ids in (("FIXED", fixed), ("TOP", top)):
        lines.append(f"*NSET, NSET={name}")
        lines += [", ".join(map(str, ids[a:a + 16])) for a in range(0, len(ids), 16)]
    lines += ["*MATERIAL, NAME=STEEL", "*ELASTIC", f"{E_STEEL}, {NU}", "*DENSITY", f"{RHO}",
              "*SOLID SECTION, ELSET=BLOCK, MATERIAL=STEEL", "",
              "*BOUNDARY", "FIXED, 1, 3",
              "*INITIAL CONDITIONS, TYPE=VELOCITY", "TOP, 3, -1.0"]
    # INC: CalculiX stops a step after 100 increments by default; railfe reads and ignores
    # it. The first field (an initial increment, which CalculiX requires and replaces by its
    # Courant increment) railfe ignores with a warning.
    lines += ["*STEP, INC=100000000", "*DYNAMIC, EXPLICIT", f"1e-7, {period}", "*END STEP"]
    return "\n".join(lines) + "\n"


def wall(cmd, cwd, env):
    """Wall time of cmd in cwd, and its standard output."""
    t = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if r.returncode != 0 or b"*ERROR" in r.stdout:
        sys.exit(f"{' '.join(cmd)} failed in {cwd}: {(r.stdout + r.stderr).decode()[-2000:]}")
    return time.perf_counter() - t, r.stdout.decode()


def increments(prog, d, period, stdout):
    """The increments a run took: railfe's summary.json; CalculiX's printed increment, kept
    for the whole step (the last one shortened: ceil)."""
    if prog == "railfe":
        import json
        return json.load(open(os.path.join(d, "run", "summary.json")))["increments"]
    dt = float(re.search(r"SELECTED time increment:\s*(\S+)", stdout).group(1))
    return math.ceil(period / dt - 1e-9)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--railfe", default="target/release/railfe")
    ap.add_argument("--out", default="out/calculix")
    a = ap.parse_args()
    if shutil.which("ccx") is None:
        sys.exit("ccx not found: apt-get install calculix-ccx")
    railfe = os.path.abspath(a.railfe)
    if not os.path.exists(railfe):
        sys.exit(f"{railfe} not found: cargo build --release")
    cpu = sorted({m.group(1) for m in re.finditer(r"model name\s*:\s*(.*)", open("/proc/cpuinfo").read())})
    print(f"CPU: {', '.join(cpu)}; {os.cpu_count()} logical CPUs")
    # Step times (s): about 180 and 1090 railfe increments, 24 and 125 CalculiX ones.
    periods = {"railfe": (2e-4, 1.2e-3), "ccx": (1.5e-5, 8e-5)}
    if os.environ.get("SIDE_BY_SIDE_SMOKE"):
        periods = {"railfe": (5e-6, 1e-5), "ccx": (2e-6, 4e-6)}
    runs = {}
    for prog, pair in periods.items():
        for n in pair:
            d = os.path.abspath(os.path.join(a.out, f"{prog}_{n:g}"))
            os.makedirs(d, exist_ok=True)
            with open(os.path.join(d, "block.inp"), "w") as f:
                f.write(deck(n))
            runs[(prog, n)] = d
    cases = [("railfe 1 thread", "railfe", 1), ("railfe 2 threads", "railfe", 2), ("CalculiX 1 thread", "ccx", 1)]
    best, incs = {}, {}
    for _ in range(a.repeat):
        for label, prog, threads in cases:
            env = dict(os.environ, OMP_NUM_THREADS=str(threads), CCX_NPROC_EQUATION_SOLVER=str(threads))
            for n in periods[prog]:
                d = runs[(prog, n)]
                cmd = ([railfe, "run", "block.inp", "--out", "run", "--quiet", "--threads", str(threads)]
                       if prog == "railfe" else ["ccx", "-i", "block"])
                t, out = wall(cmd, d, env)
                best[(label, n)] = min(best.get((label, n), float("inf")), t)
                incs[(label, n)] = increments(prog, d, n, out)
    elements = NX * NY * NZ
    print(f"block {NX} x {NY} x {NZ} C3D8R ({elements} elements), best of {a.repeat}")
    print("| program | short run | long run | ns per element-increment |")
    print("| --- | --- | --- | --- |")
    cost = {}
    for label, prog, _ in cases:
        p1, p2 = periods[prog]
        (t1, n1), (t2, n2) = [(best[(label, p)], incs[(label, p)]) for p in (p1, p2)]
        cost[label] = (t2 - t1) / ((n2 - n1) * elements) * 1e9
        print(f"| {label} | {t1:.2f} s ({n1} increments) | {t2:.2f} s ({n2}) | {cost[label]:.0f} |")
    r1, r2, c = cost["railfe 1 thread"], cost["railfe 2 threads"], cost["CalculiX 1 thread"]
    print(f"railfe is {c / r1:.1f} x CalculiX on one thread; two threads {r1 / r2:.2f} x one")


if __name__ == "__main__":
    main()
