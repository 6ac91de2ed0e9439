"""mmCIF in and out against gemmi (formats/cif.cpp, formats/cif_write.c).

- Every .cif in tests/data and ../shared/data, and a fixture gemmi writes
  here (two models, chain ids of 2 and 4 characters, a 5-character residue
  name, an insertion code, a formal charge), reads the same in molmorph as
  in gemmi, atom by atom and model by model, with author ids and with label
  ids (--label-ids / "cif+label").
- gemmi reads back what we write: the fixture through mmconvert's mmCIF
  writer, and a multi-model morph written with -o .cif and -o .cif.gz, whose
  coordinates are those of the same morph written as PDB; voids --pdb and
  track --pdb to .cif / .cif.gz hold what their PDB outputs hold.
- A PDB file and its mmCIF twin give identical `voids --json` but for the
  file name and the atom serials (TER records take serials in PDB files); a PDB output refuses ids it cannot hold and names mmCIF;
  --chain takes multi-character ids; a truncated or garbled mmCIF file
  exits 2 with file:line.
"""
import gzip
import json
import os
import re
import subprocess
import tempfile

import gemmi
from oracle import check, report, data, data_glob, MOLMORPH, BUILD  # noqa: E402

CONVERT = os.path.join(BUILD, "tools", "mmconvert")
TMP = tempfile.mkdtemp(prefix="mm_test_cif_")


def ours(path, label=False):
    """Our atoms as mmconvert dumps them: one tuple per atom, every model."""
    cmd = [CONVERT] + (["-f", "cif+label"] if label else []) + [path]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    rows = []
    for line in out.splitlines():
        f = line.split("\t")
        rows.append((int(f[0]), f[2], f[3].strip(), f[4], f[5], int(f[6]), f[7].strip(),
                     tuple(float(x) for x in f[8:11]), float(f[11]), float(f[12]),
                     f[13].upper(), int(f[14])))
    return rows


def theirs(path, label=False):
    """The same tuples from gemmi's Structure; label ids as formats/cif.h
    defines them (label_seq_id, or the author number and icode where it is
    null)."""
    st = gemmi.read_structure(path)
    rows = []
    for k, m in enumerate(st):
        for ch in m:
            for r in ch:
                seq, icode = r.seqid.num, r.seqid.icode.strip()
                chain = ch.name
                if label:
                    chain = r.subchain
                    if r.label_seq is not None:
                        seq, icode = r.label_seq, ""
                for a in r:
                    el = a.element.name.upper()
                    rows.append((k + 1, a.name, a.altloc.strip("\0 "), r.name, chain, seq, icode,
                                 (round(a.pos.x, 3), round(a.pos.y, 3), round(a.pos.z, 3)),
                                 round(a.occ, 2), round(a.b_iso, 2), el, int(r.het_flag == "H")))
    return rows


def same_atoms(path, label):
    mine, gem = ours(path, label), theirs(path, label)
    bad = [(x, y) for x, y in zip(mine, gem) if x != y]
    what = "label" if label else "author"
    check(len(mine) == len(gem) and len(mine) > 0,
          f"{path} ({what} ids): {len(mine)} atoms, gemmi {len(gem)}")
    check(not bad, f"{path} ({what} ids): {len(bad)} atoms differ, first {bad[:1]}")


def make_fixture():
    """Two models of a piece of 1UYD with ids PDB cannot hold, written by
    gemmi: chains 'AB' and 'XYZW', ligand 'PU8XY', residue 20 with icode A,
    a charged atom, model 2 shifted by 1 Å."""
    st = gemmi.read_structure(data("pdb/1UYD.cif"))
    st.remove_alternative_conformations()
    src = st[0][0]
    out = gemmi.Structure()
    out.cell = st.cell
    for k in range(2):
        m = gemmi.Model(str(k + 1))
        for name, picks in (("AB", [r for r in src if 16 <= r.seqid.num < 40]),
                            ("XYZW", [r for r in src if r.name == "PU8"] +
                             [r for r in src if r.name == "HOH"][:5])):
            ch = gemmi.Chain(name)
            for r in picks:
                r = r.clone()
                if r.name == "PU8":
                    r.name = "PU8XY"
                if r.seqid.num == 20:
                    r.seqid = gemmi.SeqId(20, "A")
                for a in r:
                    a.pos = gemmi.Position(a.pos.x + k, a.pos.y, a.pos.z)
                    if a.name == "NZ":
                        a.charge = 1
                ch.add_residue(r)
            m.add_chain(ch)
        out.add_model(m)
    out.setup_entities()
    out.assign_label_seq_id(False)
    path = os.path.join(TMP, "fixture.cif")
    out.make_mmcif_document().write_file(path)
    return path


def run(*args):
    return subprocess.run([MOLMORPH] + list(args), capture_output=True, text=True)


def readers(fixture):
    cifs = data_glob("pdb/*.cif") + data_glob("cif/*.cif") + [fixture]
    check(len(cifs) >= 2, "mmCIF files in the data")
    for path in cifs:
        for label in (False, True):
            same_atoms(path, label)
    mine = ours(fixture)
    check({a[4] for a in mine} == {"AB", "XYZW"}, "fixture: multi-character chain ids kept")
    check(any(a[3] == "PU8XY" for a in mine), "fixture: 5-character residue name kept")
    check(any(a[6] == "A" for a in mine), "fixture: insertion code kept")
    check(max(a[0] for a in mine) == 2, "fixture: two models")


def info_options(fixture):
    st = gemmi.read_structure(fixture)
    sub = sorted({r.subchain for r in st[0][0]} | {r.subchain for r in st[0][1]})
    r = run("info", "--json", "--label-ids", fixture)
    ids = sorted(c["id"] for c in json.loads(r.stdout)["chains"]) if r.returncode == 0 else None
    check(ids == sub, f"info --label-ids: chains {ids}, gemmi's subchains {sub}")
    r = run("info", "--json", fixture)
    d = json.loads(r.stdout) if r.returncode == 0 else {}
    check(sorted(c["id"] for c in d.get("chains", [])) == ["AB", "XYZW"], "info: author chains")
    cell = d.get("cell")
    check(cell is not None and abs(cell[0] - st.cell.a) < 1e-6, f"info: cell {cell} vs {st.cell.a}")
    # --chain with a multi-character id, and a comma list.
    n_ab = sum(len(res) for res in st[0]["AB"])
    for sel, want in (("AB", n_ab), ("AB,XYZW", st[0].count_atom_sites())):
        r = run("info", "--json", "--keep-water", "--keep-hydrogens", "--chain", sel, fixture)
        kept = json.loads(r.stdout)["policy"]["kept"] if r.returncode == 0 else None
        check(kept == want, f"--chain {sel}: kept {kept}, gemmi {want} atoms ({r.stderr.strip()})")


def writers(fixture):
    # mmconvert: our mmCIF writer, read back by gemmi, holds what we read.
    out = os.path.join(TMP, "back.cif")
    subprocess.run([CONVERT, fixture, "cif", out], check=True)
    a, b = ours(fixture), theirs(out)
    strip = lambda rows: [x[:11] for x in rows]  # noqa: E731 (hetatm comes from group_PDB)
    check(strip(a) == strip(b), f"gemmi reads our mmCIF as we read the fixture "
          f"({sum(x != y for x, y in zip(strip(a), strip(b)))} differ, {len(a)} vs {len(b)})")
    # morph: multi-model mmCIF, plain and gzip, against the same morph as PDB.
    x = data("pdb/1UYD.pdb")
    outs = {ext: os.path.join(TMP, "m" + ext) for ext in (".pdb", ".cif", ".cif.gz")}
    for ext, path in outs.items():
        r = run("morph", x, x, "--frames", "4", "-q", "-o", path)
        check(r.returncode == 0, f"morph -o {ext}: exit {r.returncode} {r.stderr.strip()}")
    pdb = gemmi.read_structure(outs[".pdb"])
    for ext in (".cif", ".cif.gz"):
        st = gemmi.read_structure(outs[ext])
        check(len(st) == len(pdb) == 4, f"morph {ext}: {len(st)} models, PDB {len(pdb)}")
        diff, n = 0.0, 0
        for m1, m2 in zip(st, pdb):
            a1 = [a for ch in m1 for r in ch for a in r]
            a2 = [a for ch in m2 for r in ch for a in r]
            n += len(a1) == len(a2)
            diff = max([diff] + [a.pos.dist(b_.pos) for a, b_ in zip(a1, a2)])
            names = [(a.name, r.name, r.seqid.num) for ch in m1 for r in ch for a in r]
            names2 = [(a.name, r.name, r.seqid.num) for ch in m2 for r in ch for a in r]
            check(names == names2, f"morph {ext}: model {m1.name} ids as in the PDB output")
        check(n == 4 and diff < 1e-6, f"morph {ext}: coordinates as the PDB output (max {diff})")
    with open(outs[".cif"], "rb") as f1, gzip.open(outs[".cif.gz"], "rb") as f2:
        check(f1.read() == f2.read(), "morph .cif.gz holds the .cif text")
    # PDB cannot hold chain 'AB': refused, naming mmCIF; mmCIF takes it.
    r = run("morph", fixture, fixture, "--frames", "2", "-q", "-o", os.path.join(TMP, "f.pdb"))
    check(r.returncode == 2 and ".cif" in r.stderr and "chain" in r.stderr,
          f"PDB output of chain 'AB' refused, naming mmCIF: exit {r.returncode} {r.stderr.strip()}")
    check(not os.path.exists(os.path.join(TMP, "f.pdb")), "refused PDB output not left behind")
    r = run("morph", fixture, fixture, "--frames", "2", "-q", "-o", os.path.join(TMP, "f.cif"))
    check(r.returncode == 0, f"the same morph as mmCIF: exit {r.returncode} {r.stderr.strip()}")


def without_serials(o):
    """o without its atom serials: a PDB file's TER records take serial
    numbers and mmCIF ids do not, so atoms after the first TER are
    numbered one lower in the twin (4bdf: PDB 2187 is mmCIF 2186)."""
    if isinstance(o, dict):
        return {k: without_serials(v) for k, v in o.items() if k != "serial"}
    if isinstance(o, list):
        return [without_serials(v) for v in o]
    return o


def atoms_of(path):
    """(model, chain, residue, number, atom, x, y, z, occupancy, B) per atom, by gemmi."""
    st = gemmi.read_structure(path)
    return [(m.name, ch.name, r.name, r.seqid.num, a.name, round(a.pos.x, 3), round(a.pos.y, 3),
             round(a.pos.z, 3), round(a.occ, 2), round(a.b_iso, 2))
            for m in st for ch in m for r in ch for a in r]


def report_outputs():
    """voids --pdb and track --pdb as mmCIF hold what their PDB output holds."""
    x = data("pdb/1UYD.cif")
    for cmd in (["voids", x, "--probe", "1.4"],
                ["track", data("adk/adk_dims_excerpt.dcd"), "--top", data("adk/adk_closed.pdb"),
                 "--probe", "1.4", "-q"]):
        outs = [os.path.join(TMP, cmd[0] + ext) for ext in (".pdb", ".cif", ".cif.gz")]
        for o in outs:
            r = run(*cmd, "--pdb", o, "-o", os.path.join(TMP, cmd[0] + ".txt"))
            check(r.returncode == 0, f"{cmd[0]} --pdb {o}: exit {r.returncode} {r.stderr.strip()}")
        ref = atoms_of(outs[0])
        for o in outs[1:]:
            got = atoms_of(o)
            check(got == ref and len(ref) > 0, f"{cmd[0]} --pdb {os.path.basename(o)}: gemmi reads "
                  f"{len(got)} atoms as in the PDB output ({len(ref)})")


def twins():
    for cif in data_glob("pdb/*.cif"):
        stem = cif[:-3] if cif.endswith(".gz") else cif
        pdb = data(os.path.relpath(stem[:-4] + ".pdb", os.path.dirname(os.path.dirname(stem))))
        if pdb is None:
            continue
        res = []
        for p in (pdb, cif):
            r = run("voids", "--json", "--probe", "1.4", p)
            d = json.loads(r.stdout) if r.returncode == 0 else {}
            d.pop("file", None)
            res.append(without_serials(d))
        check(res[0] and res[0] == res[1], f"voids --json of {os.path.basename(pdb)} and "
              f"{os.path.basename(cif)} agree ({len(json.dumps(res[0]))} bytes)")


def bad_inputs():
    with open(data("pdb/1UYD.cif").replace(".gz", "")) if not data("pdb/1UYD.cif").endswith(".gz") \
            else gzip.open(data("pdb/1UYD.cif"), "rt") as f:
        text = f.read()
    i = text.index("_atom_site.pdbx_PDB_model_num")
    cut = text[:text.index("\n", i + 2000) - 7]  # mid-row: a loop with a missing value
    cases = {
        "truncated.cif": cut,
        "unclosed.cif": "data_x\nloop_\n_atom_site.id\n_atom_site.Cartn_x\n;\nnot closed\n",
        "garbled.cif": text[:i] + "loop_ data_\n" + text[i:],
    }
    for name, body in cases.items():
        path = os.path.join(TMP, name)
        with open(path, "w") as f:
            f.write(body)
        r = run("info", path)
        check(r.returncode == 2 and re.search(re.escape(path) + r":\d+: ", r.stderr),
              f"{name}: exit 2 with file:line, got {r.returncode} {r.stderr.strip()}")
    path = os.path.join(TMP, "badnum.cif")
    with open(path, "w") as f:
        f.write(text.replace(" 43.", " 4x3.", 1) if " 43." in text else text + "junk")
    r = run("info", path)
    check(r.returncode == 2 and path in r.stderr and "_atom_site row" in r.stderr,
          f"bad coordinate: exit 2 naming the row, got {r.returncode} {r.stderr.strip()}")


def loop_and_pairs(fixture):
    """Both paths of the reader against gemmi: the _atom_site loop read
    straight from the text, with quoted names ("O5'", 'C A') and a standard
    uncertainty on a coordinate; and a one-atom file whose _atom_site gemmi
    writes as pairs, which goes through gemmi's cif::Table."""
    st = gemmi.read_structure(fixture)
    res = st[0][0][0]
    res[0].name, res[1].name = "O5'", "C A"
    doc = st.make_mmcif_document()
    doc.sole_block().find_values("_atom_site.Cartn_x")[2] += "(3)"
    quoted = os.path.join(TMP, "quoted.cif")
    doc.write_file(quoted)
    text = open(quoted).read()
    check("'O5''" not in text and ("\"O5'\"" in text) and "'C A'" in text and "(3)" in text,
          "quoted fixture: gemmi quoted the names and kept the uncertainty")
    one = gemmi.Structure()
    one.cell = st.cell
    m = gemmi.Model("1")
    ch = gemmi.Chain("AB")
    r = res.clone()
    while len(r) > 1:
        del r[1]
    ch.add_residue(r)
    m.add_chain(ch)
    one.add_model(m)
    one.setup_entities()
    pairs = os.path.join(TMP, "pairs.cif")
    one.make_mmcif_document().write_file(pairs, gemmi.cif.Style.PreferPairs)
    check("loop_\n_atom_site." not in open(pairs).read(), "one-atom fixture: _atom_site as pairs")
    for path in (quoted, pairs):
        for label in (False, True):
            same_atoms(path, label)


fixture = make_fixture()
readers(fixture)
loop_and_pairs(fixture)
info_options(fixture)
writers(fixture)
report_outputs()
twins()
bad_inputs()
raise SystemExit(report())
