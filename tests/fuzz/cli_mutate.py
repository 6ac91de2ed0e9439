#!/usr/bin/python3
"""CLI-level mutation loop: mutated real files through every reader command.

    /usr/bin/python3 tests/fuzz/cli_mutate.py MOLMORPH SECONDS [OUTDIR]

Seeds are the curated structures (tests/data, data/, tests/fuzz/corpus and,
when present, ../shared/data), cropped to a few hundred atoms so that one run
takes well under a second.  Each round picks a seed, applies one to four
mutations (byte flips, inserted or deleted chunks, duplicated, swapped or
truncated lines, hostile numbers written into coordinate fields, a BOM, CRLF,
DCD header integers), and runs one reader command on it with a timeout.  A
run is a finding when it exits with anything other than 0, 1, 2 or 3, dies of
a signal, times out, or prints a sanitizer report.  Findings are kept under
OUTDIR (input + command + stderr); the closing line sums runs and findings.
Use the SAN=1 binary (build-san/bin/molmorph) so memory errors are reported.
The loop is seeded by a fixed number, so the same binary repeats a session.
"""
import glob
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HOSTILE = ["1e300", "-1e300", "nan", "inf", "-inf", "99999999", "-9999.999",
           "0", "-0", "1e-320", "12345678901234567890", "", "  ", "1.2.3", "0x10"]
COMMANDS = [
    ["info", "{f}"], ["info", "{f}", "--json"], ["spheres", "{f}"],
    ["voids", "{f}", "--json"], ["voids", "{f}", "--probe", "1.4"],
    ["hierarchy", "{f}", "--json"], ["track", "{f}", "--json"],
    ["morph", "{f}", "{f}", "--frames", "3", "-o", "{out}/m.pdb"],
]
DCD_COMMANDS = [["track", "{f}", "--top", "{top}", "--json"], ["info", "{f}"]]


def seeds():
    pats = ["tests/data/**/*.pdb*", "tests/data/**/*.xyz*", "data/*.pdb",
            "tests/fuzz/corpus/**/*"]
    shared = os.path.join(ROOT, "..", "shared", "data")
    if os.path.isdir(shared):
        pats += [os.path.join(shared, p) for p in ["odd/*", "pdb/*.pdb", "xyz/*.xyz"]]
    files = set()
    for p in pats:
        for f in glob.glob(os.path.join(ROOT, p), recursive=True):
            if os.path.isfile(f) and os.path.getsize(f) < 2_000_000:
                files.add(os.path.realpath(f))
    return sorted(files)


def crop(data, lines=400):
    """Keeps the first `lines` lines of a text file, so a run stays short."""
    if data[:2] == b"\x1f\x8b":
        return data
    parts = data.split(b"\n")
    return b"\n".join(parts[:lines]) + (b"\n" if len(parts) > lines else b"")


def hostile_number(rng, data):
    """Writes a hostile number into a PDB coordinate field or an xyz column."""
    lines = data.split(b"\n")
    idx = [i for i, l in enumerate(lines) if l.startswith((b"ATOM", b"HETATM"))]
    if idx:
        i = rng.choice(idx)
        l = lines[i].ljust(54)
        start = rng.choice([30, 38, 46, 54])
        v = rng.choice(HOSTILE).encode()[:8].rjust(8)
        lines[i] = l[:start] + v + l[start + 8:]
    elif len(lines) > 2:
        i = rng.randrange(len(lines))
        cols = lines[i].split()
        if cols:
            cols[rng.randrange(len(cols))] = rng.choice(HOSTILE).encode()
            lines[i] = b" ".join(cols)
    return b"\n".join(lines)


def mutate(rng, data):
    ops = ["flip", "insert", "delete", "dupline", "swapline", "truncate", "number",
           "bom", "crlf", "zero"]
    for _ in range(rng.randint(1, 4)):
        op = rng.choice(ops)
        n = len(data)
        if op == "flip" and n:
            i = rng.randrange(n)
            data = data[:i] + bytes([rng.randrange(256)]) + data[i + 1:]
        elif op == "insert":
            i = rng.randrange(n + 1)
            data = data[:i] + os.urandom(rng.randint(1, 64)) + data[i:]
        elif op == "delete" and n:
            i = rng.randrange(n)
            data = data[:i] + data[i + rng.randint(1, 200):]
        elif op in ("dupline", "swapline"):
            lines = data.split(b"\n")
            if len(lines) > 2:
                i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
                if op == "dupline":
                    lines.insert(i, lines[j] * rng.choice([1, 1, 2, 50]))
                else:
                    lines[i], lines[j] = lines[j], lines[i]
                data = b"\n".join(lines)
        elif op == "truncate" and n:
            data = data[:rng.randrange(n)]
        elif op == "number":
            data = hostile_number(rng, data)
        elif op == "bom":
            data = b"\xef\xbb\xbf" + data
        elif op == "crlf":
            data = data.replace(b"\n", b"\r\n")
        elif op == "zero" and n > 8:
            i = rng.randrange(n - 4)
            data = data[:i] + b"\0\0\0\0" + data[i + 4:]
    return data


def dcd_mutate(rng, data):
    """Changes header integers (frames, atoms, dimensions, record markers)."""
    b = bytearray(data)
    for _ in range(rng.randint(1, 3)):
        off = rng.choice([0, 4, 8, 12, 16, 20, 36, 48, 84, 88, 92, 96, 100, 104])
        off = min(off, max(0, len(b) - 4))
        val = rng.choice([0, 1, 2, 4, 3341, 2**31 - 1, 2**32 - 1, rng.randrange(2**32)])
        b[off:off + 4] = val.to_bytes(4, rng.choice(["little", "big"]))
    if rng.random() < 0.3 and len(b) > 100:
        del b[rng.randrange(100, len(b)):]
    return bytes(b)


def finding(rc, err, timed_out):
    if timed_out:
        return "timeout"
    if rc < 0:
        return f"signal {-rc}"
    if rc not in (0, 1, 2, 3):
        return f"exit {rc}"
    for needle in ("AddressSanitizer", "LeakSanitizer", "runtime error:", "Assertion"):
        if needle in err:
            return needle
    return None


def run_one(molmorph, rng, src, work, dcd):
    ext = os.path.basename(src).split(".", 1)[-1] if "." in os.path.basename(src) else "pdb"
    with open(src, "rb") as fh:
        data = fh.read()
    if dcd:
        data, ext, cmds = dcd_mutate(rng, data[:300000]), "dcd", DCD_COMMANDS
    else:
        data, cmds = mutate(rng, crop(data)), COMMANDS
    path = os.path.join(work, "in." + ext)
    with open(path, "wb") as fh:
        fh.write(data)
    cmd = [a.format(f=path, out=work, top=dcd or "") for a in rng.choice(cmds)]
    env = dict(os.environ, OMP_NUM_THREADS=str(rng.choice([1, 2])),
               ASAN_OPTIONS="detect_leaks=1:abort_on_error=0",
               UBSAN_OPTIONS="print_stacktrace=1")
    try:
        p = subprocess.run([molmorph] + cmd, stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, timeout=20, env=env)
        return cmd, data, finding(p.returncode, p.stderr.decode(errors="replace"), False), p.stderr
    except subprocess.TimeoutExpired:
        return cmd, data, "timeout", b""


def main():
    molmorph, seconds = sys.argv[1], float(sys.argv[2])
    out = sys.argv[3] if len(sys.argv) > 3 else "build/cli-mutate"
    os.makedirs(out, exist_ok=True)
    rng = random.Random(20261215)
    pool = seeds()
    dcds = [f for f in pool if f.endswith(".dcd")]
    texts = [f for f in pool if not f.endswith((".dcd", ".psf"))]
    tops = {d: os.path.join(os.path.dirname(d), "adk_closed.pdb") for d in dcds}
    runs = found = 0
    kinds = {}
    end = time.monotonic() + seconds
    work = tempfile.mkdtemp(prefix="mm-mutate-")
    try:
        while time.monotonic() < end:
            use_dcd = dcds and rng.random() < 0.15
            src = rng.choice(dcds if use_dcd else texts)
            top = tops.get(src) if use_dcd else None
            if use_dcd and not os.path.exists(top):
                continue
            cmd, data, kind, err = run_one(molmorph, rng, src, work, top)
            runs += 1
            if kind:
                found += 1
                kinds[kind] = kinds.get(kind, 0) + 1
                d = os.path.join(out, f"finding-{found:04d}")
                os.makedirs(d, exist_ok=True)
                with open(os.path.join(d, "input"), "wb") as fh:
                    fh.write(data)
                with open(os.path.join(d, "what.txt"), "w") as fh:
                    fh.write(f"{kind}\nseed file: {src}\ncommand: {' '.join(cmd)}\n")
                with open(os.path.join(d, "stderr"), "wb") as fh:
                    fh.write(err[-20000:])
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"seeds {len(pool)}; runs {runs}; findings {found} {kinds}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
