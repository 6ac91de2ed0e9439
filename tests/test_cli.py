"""The command line as a user meets it: help, exit codes, messages that name
file and line, no output file left behind on failure, '-' for stdin/stdout,
byte-identical reruns."""
import gzip
import os
import subprocess
import sys
import tempfile
from oracle import check, report, data, MOLMORPH  # noqa: E402




def run(*args, stdin=None):
    return subprocess.run([MOLMORPH, *args], input=stdin, capture_output=True)


def commands():
    out = run("--help").stdout.decode()
    lines = out.split("commands:\n", 1)[1].split("\n\n", 1)[0].splitlines()
    return [l.split()[0] for l in lines if l.strip()]


def test_help():
    p = run("--help")
    check(p.returncode == 0 and b"usage: molmorph" in p.stdout, "--help")
    check(run("--version").stdout.startswith(b"molmorph "), "--version")
    check(run().returncode == 1, "no command is a usage error")
    check(run("frobnicate").returncode == 1, "unknown command is a usage error")
    cmds = commands()
    check(len(cmds) >= 3, f"command list {cmds}")
    for c in cmds:
        h = run(c, "--help")
        check(h.returncode == 0 and b"usage: molmorph " + c.encode() in h.stdout, f"{c} --help")
        check(run("help", c).stdout == h.stdout, f"help {c} equals {c} --help")
        check(run(c, "--no-such-option").returncode == 1, f"{c}: unknown option exits 1")


def bad_inputs(tmp):
    good = "ATOM      1  CA  ALA A   1      11.104   6.134  -6.504  1.00  0.00           C\n"
    cases = {
        "empty.pdb": b"",
        "noatoms.pdb": b"REMARK nothing\nEND\n",
        "letters.pdb": (good + good.replace("11.104", "11.1x4")).encode(),
        "nan.pdb": good.replace("11.104", "   nan").encode(),
        "inf.pdb": good.replace("  6.134", "    inf").encode(),
        "trunc.pdb": (good + good[:40] + "\n").encode(),
        "random.pdb": bytes((i * 7919 + 13) % 256 for i in range(5000)),
        "broken.pdb.gz": (lambda z: z[:len(z) // 2])(gzip.compress("".join(
            good.replace("  1  ", "%3d  " % (i % 1000)) for i in range(2000)).encode())),
        "count.xyz": b"5\nc\nC 0 0 0\n",
        "negative.xyz": b"-1\nc\nC 0 0 0\n",
        "absurd.xyz": b"123456789012\nc\nC 0 0 0\n",
        "short.xyz": b"1\nc\nC 0 0\n",
        "overflow.xyz": b"1\nc\nC 1e400 0 0\n",
    }
    for name, data in cases.items():
        path = os.path.join(tmp, name)
        with open(path, "wb") as f:
            f.write(data)
        yield name, path
    yield "directory", tmp
    yield "missing", os.path.join(tmp, "does-not-exist.pdb")


def test_bad_input(tmp):
    out = os.path.join(tmp, "out.xyzr")
    for name, path in list(bad_inputs(tmp)):
        for cmd in ("info", "spheres"):
            args = [cmd, path] + (["-o", out] if cmd == "spheres" else [])
            p = run(*args)
            err = p.stderr.decode(errors="replace")
            check(p.returncode == 2, f"{cmd} {name}: exit {p.returncode}, want 2 ({err.strip()})")
            check(path in err, f"{cmd} {name}: message names the file: {err.strip()}")
            check("Traceback" not in err and "Sanitizer" not in err, f"{cmd} {name}: clean failure")
        check(not os.path.exists(out), f"{name}: no output file left behind")
        check(not [f for f in os.listdir(tmp) if ".tmp" in f], f"{name}: no temporary left behind")
    p = run("spheres", os.path.join(tmp, "letters.pdb"))
    check(b"letters.pdb:2: x coordinate" in p.stderr, "message is FILE:LINE: what")
    # info reports an empty selection (kept 0); commands that need atoms refuse it.
    p = run("info", data("adk/adk_closed.pdb"), "--chain", "Q")
    check(p.returncode == 0 and b"kept 0;" in p.stdout, "info reports an empty selection")
    p = run("spheres", data("adk/adk_closed.pdb"), "--chain", "Q")
    check(p.returncode == 2 and b"no atoms left" in p.stderr, "empty selection exits 2")
    check(run("info", data("adk/adk_closed.pdb"), "--model", "2").returncode == 2,
          "missing model exits 2")
    check(run("spheres", "--probe", "abc", "x.pdb").returncode == 1, "bad option value exits 1")


def test_streams(tmp):
    src = data("pdb/1UYD.pdb")
    direct = run("spheres", src, "-q")
    with open(src, "rb") as f:
        piped = run("spheres", "-", "-q", stdin=f.read())
    check(direct.returncode == 0 and direct.stdout == piped.stdout, "'-' reads stdin")
    out = os.path.join(tmp, "s.xyzr")
    check(run("spheres", src, "-q", "-o", out).returncode == 0, "-o writes a file")
    with open(out, "rb") as f:
        check(f.read() == direct.stdout, "-o and stdout agree")
    check(run("spheres", src, "-q", "-o", "-").stdout == direct.stdout, "-o - is stdout")
    check(run("spheres", src, "-q").stdout == direct.stdout, "byte-identical reruns")
    p = run("spheres", data("pdb/1ATP.pdb"), "-o", out)
    check(b"warning" in p.stderr and b"Mn" in p.stderr, "unknown radius warns naming the element")
    check(p.stderr.count(b"\n") == 1, "one warning line")
    p = run("spheres", data("pdb/1ATP.pdb"), "-q", "-o", out)
    check(p.stderr == b"", "--quiet silences warnings")
    a = run("spheres", src, "-q", "--probe", "1.4").stdout.split(b"\n")[0].split()
    b = direct.stdout.split(b"\n")[0].split()
    check(abs(float(a[3]) - float(b[3]) - 1.4) < 1e-9, "--probe adds to the radius")
    info = run("info", data("pdb/1ATP.pdb"), "--json")
    check(info.returncode == 0 and b'"ATP"' in info.stdout, "info --json lists ligands")


def test_voids(tmp):
    """voids: JSON reruns are byte-identical; --pdb puts one VOI pseudo-atom
    per void after the atoms, which gemmi and PyMOL read."""
    src = data("pdb/1UYD.pdb")
    a = run("voids", src, "--probe", "1.4", "--json", "-q")
    b = run("voids", src, "--probe", "1.4", "--json", "-q")
    check(a.returncode == 0 and a.stdout == b.stdout, "voids --json is byte-identical between runs")
    import json
    r = json.loads(a.stdout)
    check(r["betti"][2] == len(r["voids"]) and r["probe"] == 1.4, "one void per unit of beta2")
    check(all(v["atoms"] and v["volume"] >= 0 and len(v["center"]) == 3 for v in r["voids"]),
          "every void has lining atoms, a volume and a centre")
    pdb = os.path.join(tmp, "voids.pdb")
    check(run("voids", src, "--probe", "1.4", "-q", "--pdb", pdb).returncode == 0, "voids --pdb")
    import gemmi
    st = gemmi.read_structure(pdb)
    voi = [cra for cra in st[0].all() if cra.residue.name == "VOI"]
    check(len(voi) == len(r["voids"]), f"{len(voi)} VOI pseudo-atoms for {len(r['voids'])} voids")
    # Each pseudo-atom's radius (B-factor, 2 decimals) is that of the sphere
    # of the void's molecular-surface volume, so a cavity looks its size.
    import math
    want = {v["id"]: (3 * v["ms_volume"] / (4 * math.pi)) ** (1 / 3) for v in r["voids"]}
    bad = [(c.residue.seqid.num, c.atom.b_iso) for c in voi
           if abs(c.atom.b_iso - want.get(c.residue.seqid.num, -1)) > 0.0051]
    check(voi and not bad, f"VOI radii = (3 V_ms / 4 pi)^(1/3) of the JSON (off: {bad[:3]})")
    pml = subprocess.run(["env", "PATH=/usr/bin:/bin", "pymol", "-cq", "-d",
                          f"load {pdb}, v\nprint('VOI', cmd.count_atoms('resn VOI'))"],
                         capture_output=True, text=True)
    check(f"VOI {len(voi)}" in pml.stdout, f"PyMOL sees the VOI atoms: {pml.stdout.strip()}")


def test_odd_names(tmp):
    """Bytes that are not UTF-8 in chain and residue names: the JSON stays
    whole (every lining atom listed, odd bytes as U+FFFD, checked against
    the same file with plain names) and info keeps the chain and the ligand."""
    import json
    with open("data/c60.pdb", "rb") as fh:
        plain = fh.read()
    odd = plain.replace(b" C60 A ", b" C\xe90 \xff ")
    path = os.path.join(tmp, "odd.pdb")
    with open(path, "wb") as fh:
        fh.write(odd)
    a = json.loads(run("voids", "data/c60.pdb", "--json", "-q").stdout)
    p = run("voids", path, "--json", "-q")
    check(p.returncode == 0, f"voids on odd names: exit {p.returncode}")
    b = json.loads(p.stdout.decode("utf-8"))
    check(len(b["voids"]) == len(a["voids"]) >= 1, "the same voids with odd names")
    check(all(len(x["atoms"]) == len(y["atoms"]) > 0 for x, y in zip(a["voids"], b["voids"])),
          "every lining atom is kept when names are not UTF-8")
    names = {(t["chain"], t["resname"]) for v in b["voids"] for t in v["atoms"]}
    check(names == {("\ufffd", "C\ufffd0")}, f"odd bytes become U+FFFD: {names}")
    info = run("info", path, "--json")
    j = json.loads(info.stdout.decode("utf-8"))
    check(info.returncode == 0 and [c["id"] for c in j["chains"]] == ["\ufffd"],
          f"info keeps the chain: {j.get('chains')}")
    check([l["resname"] for l in j["ligands"]] == ["C\ufffd0"], f"info keeps the ligand: {j.get('ligands')}")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        test_odd_names(tmp)
        test_help()
        test_bad_input(tmp)
        test_streams(tmp)
        test_voids(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
