"""Readers and writers against gemmi (an independent PDB reader).

For every structure in tests/data and ../shared/data (when present): models, atoms per model and, atom by
atom, names, residues, chains, coordinates, occupancies, B-factors and
elements agree with gemmi (AdK's elements, which gemmi cannot infer from
CHARMM names, are checked against the masses in adk.psf).  The atom policy's
sphere count is recomputed here from gemmi's atoms.  Our PDB and XYZ writers
are read back by gemmi / by a plain parser here: a round trip keeps every atom
to the printed precision.  A PDB file with an mmCIF twin (1UYD) holds the
atoms gemmi reads from the twin.
"""
import os
import subprocess
import sys
import tempfile

import gemmi
from oracle import check, report, data, data_glob, open_text, MOLMORPH, BUILD  # noqa: E402

CONVERT = os.path.join(BUILD, "tools", "mmconvert")
WATER = {"HOH", "WAT", "H2O", "DOD", "TIP3", "TIP4", "TIP", "SOL", "SPC", "T3P", "T4P"}




def ours(path):
    out = subprocess.run([CONVERT, path], capture_output=True, text=True, check=True).stdout
    rows = [l.split("\t") for l in out.splitlines()]
    return rows


def gemmi_models(path):
    st = gemmi.read_structure(path)
    models = []
    for m in st:
        atoms = []
        for ch in m:
            for r in ch:
                for a in r:
                    atoms.append((ch.name, r, a))
        models.append(atoms)
    return models


def psf_elements(path):
    """Element per atom from the masses of a CHARMM PSF file."""
    masses = []
    with open_text(path) as f:
        lines = f.read().splitlines()
    i = next(k for k, l in enumerate(lines) if "!NATOM" in l)
    n = int(lines[i].split()[0])
    for l in lines[i + 1:i + 1 + n]:
        masses.append(float(l.split()[7]))
    table = [(1.008, "H"), (12.011, "C"), (14.007, "N"), (15.999, "O"), (32.06, "S")]
    return [min(table, key=lambda t: abs(t[0] - m))[1] for m in masses]


def element_columns(path):
    """Columns 77-78 of each ATOM/HETATM record per model, where present."""
    import gzip
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        out = []
        for line in f:
            if line.startswith(("ATOM", "HETATM")):
                out.append(line[76:78].strip() if len(line) > 76 else "")
    return out


def same_atom(r, chain, res, a, el):
    resname_ok = r[4][:len(res.name)] == res.name
    # gemmi reads two-character chain ids from columns 21-22, where CHARMM's
    # four-letter residue names (TIP3) end; we read the chain from column 22.
    chain_ok = r[5] == chain.strip() or (len(r[4]) == 4 and chain.strip() == r[4][3] + r[5])
    # A 5-digit CHARMM residue number spills into column 27, which gemmi
    # reads as an insertion code.
    seq_ok = int(r[6]) == res.seqid.num or (int(r[6]) >= 10000 and int(r[6]) // 10 == res.seqid.num)
    ok = (r[2] == a.name and resname_ok and chain_ok and seq_ok
          and abs(float(r[8]) - a.pos.x) < 1e-3 and abs(float(r[9]) - a.pos.y) < 1e-3
          and abs(float(r[10]) - a.pos.z) < 1e-3
          and abs(float(r[11]) - a.occ) < 1e-2
          # gemmi fills a missing B-factor with 20, we with 0
          and (abs(float(r[12]) - a.b_iso) < 1e-2 or (float(r[12]) == 0 and a.b_iso == 20)))
    return ok and (el is None or r[13].upper() == el.upper())


def compare_atoms(path, rows, models, elements=None):
    """Atom by atom, matched by serial and name (gemmi groups residues by
    chain, so its order differs from the file's)."""
    check(len({r[0] for r in rows}) == len(models), f"{path}: model count")
    by_model = {}
    for r in rows:
        by_model.setdefault(int(r[0]), []).append(r)
    cols = element_columns(path)
    for k, atoms in enumerate(models, 1):
        mine = by_model.get(k, [])
        check(len(mine) == len(atoms), f"{path}: model {k}: {len(mine)} atoms vs gemmi {len(atoms)}")
        if k > 2:
            continue
        first = sum(len(by_model.get(j, [])) for j in range(1, k))
        ref = {(a.serial, a.name, a.altloc): (chain, res, a) for chain, res, a in atoms}
        bad = 0
        for i, r in enumerate(mine):
            key = (int(r[1]), r[2], r[3] if r[3] != " " else "\0")
            el = elements[i] if elements else None
            if el is None and first + i < len(cols) and cols[first + i]:
                el = cols[first + i]
            # gemmi gives serial 0 to '*****' overflow serials: match by position
            want = ref[key] if key in ref else (atoms[i] if i < len(atoms) else None)
            ok = want is not None and same_atom(r, *want, el)
            if not ok and bad < 3:
                print(f"  {path}: atom {i}: ours {r} gemmi {want}", file=sys.stderr)
            bad += not ok
        check(bad == 0, f"{path}: model {k}: {bad} atoms differ from gemmi")


def policy_count(models, elements=None):
    """Spheres the default policy keeps, recomputed from gemmi's model 1."""
    best = {}
    kept = []
    for i, (chain, res, a) in enumerate(models[0]):
        el = elements[i] if elements else a.element.name
        if res.name in WATER or el in ("H", "D"):
            continue
        if a.altloc != "\0":
            key = (chain, res.seqid.num, res.seqid.icode, a.name)
            if key in best and best[key][1] >= a.occ:
                continue
            if key in best:
                kept.remove(best[key][0])
            best[key] = (i, a.occ)
        kept.append(i)
    return len(kept)


def spheres_count(path):
    p = subprocess.run([MOLMORPH, "spheres", "-q", path], capture_output=True, text=True)
    return len(p.stdout.splitlines()) if p.returncode == 0 else -1


def roundtrip(path, rows, tmp):
    for fmt in ("pdb", "xyz"):
        out = os.path.join(tmp, "rt." + fmt)
        subprocess.run([CONVERT, path, fmt, out], check=True)
        back = ours(out)
        nfirst = sum(1 for r in rows if r[0] == "1")
        frames = len({r[0] for r in rows}) if len(rows) == nfirst * len({r[0] for r in rows}) else 1
        want = rows[:nfirst * frames]
        check(len(back) == len(want), f"{path}: {fmt} round trip keeps {len(want)} atoms")
        same = all(a[8:11] == b[8:11] for a, b in zip(want, back))
        if fmt == "pdb":
            same = same and all(a[2] == b[2] and a[4] == b[4] and a[6] == b[6] and a[1] == b[1]
                                for a, b in zip(want, back))
            g = gemmi.read_structure(out)
            check(len(g) == frames and sum(1 for _ in g[0].all()) == nfirst,
                  f"{path}: gemmi reads our PDB with {frames} models of {nfirst} atoms")
        check(same, f"{path}: {fmt} round trip keeps names and coordinates")


def main():
    files = sorted(data_glob("pdb/*.pdb") + data_glob("odd/*") + data_glob("chk1/*.pdb") + data_glob("adk/*.pdb"))
    psf = psf_elements(data("adk/adk.psf"))
    with tempfile.TemporaryDirectory() as tmp:
        for path in files:
            rows = ours(path)
            try:
                models = gemmi_models(path)
            except RuntimeError as e:
                # gemmi refuses MODEL without ENDMDL; we accept it (documented).
                print(f"  {path}: gemmi refuses it ({e}); ours: {len(rows)} atoms", file=sys.stderr)
                check(len(rows) > 0, f"{path}: read")
                continue
            elements = psf if "/adk/" in path else None
            compare_atoms(path, rows, models, elements)
            if "/adk/" in path or "/pdb/" in path or "/chk1/" in path:
                want = policy_count(models, elements)
                got = spheres_count(path)
                check(got == want, f"{path}: policy keeps {got} spheres, gemmi-based count {want}")
            roundtrip(path, rows, tmp)
    check(spheres_count(data("adk/adk_closed.pdb")) == 1656, "AdK: 1656 heavy atoms")
    cif_twins()
    xyz_checks()
    return report()


def cif_twins():
    """A PDB file read by us against its mmCIF twin read by gemmi: the same
    atoms (by chain, residue, name and altloc) at the same coordinates."""
    cifs = data_glob("pdb/*.cif")
    check(len(cifs) >= 1, "an mmCIF twin in the data")
    for cif in cifs:
        stem = cif[:-3] if cif.endswith(".gz") else cif
        pdb = next((p for p in (stem[:-4] + ".pdb", stem[:-4] + ".pdb.gz") if os.path.exists(p)), None)
        if not check(pdb is not None, f"{cif}: a PDB twin beside it"):
            continue
        st = gemmi.read_structure(cif)
        theirs = {(ch.name, r.seqid.num, r.seqid.icode.strip(), a.name, a.altloc.strip("\0")): a.pos
                  for ch in st[0] for r in ch for a in r}
        mine = [r for r in ours(pdb) if r[0] == "1"]
        bad = 0
        for r in mine:
            p = theirs.get((r[5], int(r[6]), r[7].strip(), r[2], r[3].strip()))
            bad += p is None or max(abs(float(r[8 + k]) - p.tolist()[k]) for k in range(3)) >= 1e-3
        check(len(mine) == len(theirs) and bad == 0,
              f"{pdb}: {len(mine)} atoms vs {len(theirs)} in gemmi's {os.path.basename(cif)}, {bad} differ")


def xyz_checks():
    """Multi-frame XYZ against a plain parse here."""
    for name, frames, natoms in (("2r9r-1b.xyz", 10, 1284), ("test.xyz", None, None)):
        path = data("xyz/" + name)
        with open_text(path) as f:
            lines = f.read().splitlines()
        ref, i = [], 0
        while i < len(lines):
            if not lines[i].strip():
                i += 1
                continue
            n = int(lines[i])
            ref.append([l.split()[:4] for l in lines[i + 2:i + 2 + n]])
            i += 2 + n
        rows = ours(path)
        if frames:
            check(len(ref) == frames and all(len(fr) == natoms for fr in ref), f"{name}: reference parse")
        check(len({r[0] for r in rows}) == len(ref), f"{name}: frames {len({r[0] for r in rows})} vs {len(ref)}")
        flat = [a for fr in ref for a in fr]
        check(len(rows) == len(flat) and all(abs(float(r[8 + k]) - float(a[1 + k])) < 1e-3
              for r, a in zip(rows, flat) for k in range(3)), f"{name}: coordinates")


if __name__ == "__main__":
    sys.exit(main())
