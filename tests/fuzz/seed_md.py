"""Seeds for the GRO and PSF fuzz targets: small valid files of every
layout the readers take, cut from the AdK topology in tests/data (GRO from
MDAnalysis' GROWriter).  Usage: seed_md.py gro|psf OUTDIR"""
import gzip
import os
import sys
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
ADK = os.path.join(HERE, "..", "data", "adk")


def gro_seeds(out):
    warnings.simplefilter("ignore")
    import MDAnalysis as mda
    u = mda.Universe(os.path.join(ADK, "adk_closed.pdb"))
    sel = u.atoms[:40]
    sel.write(os.path.join(out, "adk40.gro"))
    text = open(os.path.join(out, "adk40.gro")).read().splitlines()
    body = text[2:-1]
    two = [f"frame t= {t:.5f} step= {s}" for t, s in ((0, 0), (2, 1000))]
    with open(os.path.join(out, "multi.gro"), "w") as f:
        for title in two:
            f.write(title + "\n" + text[1] + "\n" + "\n".join(body) + "\n")
            f.write("   5.00000   6.00000   7.00000   0.00000   0.00000   1.00000"
                    "   0.00000   1.50000   2.00000\n")
    with open(os.path.join(out, "vel.gro"), "w") as f:
        f.write("vel\n    2\n")
        f.write("    1SOL     OW    1   0.126   1.624   1.679  0.1227 -0.0580  0.0434\n")
        f.write("    1SOL    HW1    2   0.190   1.661   1.747  0.8085  0.3191 -0.7791\n")
        f.write("   1.86206   1.86206   1.86206\n")


def psf_seeds(out):
    with gzip.open(os.path.join(ADK, "adk.psf.gz"), "rt") as f:
        lines = f.read().splitlines()
    iatom = next(i for i, l in enumerate(lines) if "!NATOM" in l)
    ibond = next(i for i, l in enumerate(lines) if "!NBOND" in l)
    atoms = lines[iatom + 1:iatom + 31]
    bonds = []
    for l in lines[ibond + 1:]:
        if not l.strip():
            break
        v = [int(x) for x in l.split()]
        bonds += [(v[i], v[i + 1]) for i in range(0, len(v), 2)]
    bonds = [b for b in bonds if max(b) <= 30]
    def write(name, header, atom_lines):
        with open(os.path.join(out, name), "w") as f:
            f.write(header + "\n\n       1 !NTITLE\n* seed\n\n")
            f.write(f"{len(atom_lines):8d} !NATOM\n" + "\n".join(atom_lines) + "\n\n")
            f.write(f"{len(bonds):8d} !NBOND: bonds\n")
            flat = [x for b in bonds for x in b]
            for i in range(0, len(flat), 8):
                f.write("".join(f"{x:8d}" for x in flat[i:i + 8]) + "\n")
            f.write("\n")
    write("std.psf", "PSF CMAP CHEQ", atoms)
    ext = []
    for l in atoms:
        t = l.split()
        ext.append(f"{int(t[0]):10d} {t[1]:<8s} {t[2]:<8s} {t[3]:<8s} {t[4]:<8s} {t[5]:<4s} "
                   f"{float(t[6]):14.6f}{float(t[7]):14.4f}{0:8d}")
    write("ext.psf", "PSF EXT", ext)


if __name__ == "__main__":
    os.makedirs(sys.argv[2], exist_ok=True)
    (gro_seeds if sys.argv[1] == "gro" else psf_seeds)(sys.argv[2])
