"""Tracking against independent references.

Per frame, the Betti numbers `molmorph track` reports equal GUDHI's (exact
weighted alpha complex) on the spheres `molmorph spheres ... --frame K`
exports: sampled frames of the adk_dims.dcd excerpt in tests/data (and of the
full file), the NMR ensemble, the CHK1 ensemble as a list of files (the last
and the full DCD need ../shared/data).  A protein moved rigidly frame by frame keeps every void
on one track.  And the CHK1 ensemble's persistent tracks are compared with
the residues near fpocket/mdpocket's pocket density (printed; most of our
persistent-track residues must be mdpocket pocket residues too)."""
import json
import os
import subprocess
import sys
import tempfile

import gemmi
import gudhi
import numpy as np
from oracle import check, report, data, shared, skipped, MOLMORPH  # noqa: E402




def gudhi_betti(xyzr):
    s = np.loadtxt(xyzr, ndmin=2)
    st = gudhi.AlphaComplex(points=s[:, :3].tolist(), weights=(s[:, 3] ** 2).tolist(),
                            precision="exact").create_simplex_tree()
    st.prune_above_filtration(0)
    st.compute_persistence(persistence_dim_max=True)
    return (st.betti_numbers() + [0, 0, 0])[:3]


def track(args, tmp):
    out = os.path.join(tmp, "t.json")
    p = subprocess.run([MOLMORPH, "track", *args, "--json", "-o", out, "-q"], capture_output=True, text=True)
    check(p.returncode == 0, f"track {args}: {p.stderr.strip()}")
    return json.load(open(out)) if p.returncode == 0 else None


def per_frame(name, src_args, frames, probe, tmp):
    r = track(src_args + ["--probe", str(probe)], tmp)
    if not r:
        return
    for k in frames:
        x = os.path.join(tmp, "f.xyzr")
        subprocess.run([MOLMORPH, "spheres", *src_args, "--frame", str(k), "--probe", str(probe),
                        "-q", "-o", x], check=True)
        ours = r["frames"][k - 1]["betti"]
        ref = gudhi_betti(x)
        check(ours == ref, f"{name} frame {k} probe {probe}: ours {ours} GUDHI {ref}")


def rigid(tmp):
    st = gemmi.read_structure(data("pdb/1UYD.pdb"))
    st.remove_ligands_and_waters()
    st.remove_hydrogens()
    rng = np.random.default_rng(5)
    out = gemmi.Structure()
    for k in range(6):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        m = gemmi.Model(str(k + 1))
        w, x, y, z = q
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        t = rng.uniform(-20, 20, 3)
        for ch in st[0]:
            c2 = gemmi.Chain(ch.name)
            for res in ch:
                r2 = gemmi.Residue()
                r2.name, r2.seqid = res.name, res.seqid
                for a in res:
                    a2 = a.clone()
                    a2.pos = gemmi.Position(*(R @ np.array(a.pos.tolist()) + t))
                    r2.add_atom(a2)
                c2.add_residue(r2)
            m.add_chain(c2)
        out.add_model(m)
    path = os.path.join(tmp, "rigid.pdb")
    out.write_pdb(path)
    r = track([path, "--probe", "1.4"], tmp)
    if not r:
        return
    # PDB coordinates carry 0.0005 Å of rounding, enough to open or close a
    # void of a few thousandths of Å³; every void above that noise must stay
    # on one track through the rigid motion.
    big = [t for t in r["tracks"] if t["max_volume"] >= 0.01]
    n0 = sum(1 for v in r["frames"][0]["voids"] if v["volume"] >= 0.01)
    full = sum(1 for t in big if t["frames_present"] == 6 and len(t["events"]) == 1)
    check(n0 > 0 and len(big) == n0 and full == n0,
          f"rigid motion: {n0} voids >= 0.01 Å³ in frame 1, {len(big)} such tracks, {full} present in all 6 frames")
    tiny = [t for t in r["tracks"] if t["max_volume"] < 0.01]
    print(f"  rigid 1UYD: {len(big)} tracks >= 0.01 Å³ stable; {len(tiny)} below it "
          f"(present in {[t['frames_present'] for t in tiny]} of 6 frames)", file=sys.stderr)


def mdpocket(tmp):
    if not shared("chk1/fpocket-mdpocket-input.txt"):
        return skipped("CHK1 tracks against mdpocket's pockets")
    r = track([data("chk1/fpocket-mdpocket-input.txt"), "--probe", "1.4"], tmp)
    if not r:
        return
    iso = [l for l in open(data("chk1/fpocket-mdpocket-mdpout_freq_iso_0_5.pdb"))
           if l.startswith("ATOM")]
    st = gemmi.read_structure(data("chk1/2yex.pdb"))
    ns = gemmi.NeighborSearch(st[0], st.cell, 5).populate()
    near = set()
    for l in iso:
        p = gemmi.Position(float(l[30:38]), float(l[38:46]), float(l[46:54]))
        for m in ns.find_atoms(p, "\0", radius=3.0):
            cra = m.to_cra(st[0])
            if cra.residue.het_flag == "A":
                near.add(cra.residue.seqid.num)
    ours = {int(s.split()[1].split(":")[0]) for t in r["tracks"] if t["frames_present"] >= 5
            for s in t["lining_residues"]}
    both = ours & near
    prec = len(both) / max(1, len(ours))
    print(f"  CHK1: {len(r['tracks'])} tracks; residues lining tracks present in >= 5 of 10 frames: "
          f"{len(ours)}; mdpocket pocket residues (within 3 Å of its 0.5 frequency iso-surface): "
          f"{len(near)}; shared {len(both)} ({prec:.0%} of ours, {len(both) / max(1, len(near)):.0%} of mdpocket's)",
          file=sys.stderr)
    check(len(ours) > 0 and prec >= 0.5, "most persistent-track residues are mdpocket pocket residues")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        top = ["--top", data("adk/adk_closed.pdb")]
        per_frame("adk_dims_excerpt.dcd", [data("adk/adk_dims_excerpt.dcd")] + top, (1, 6, 11), 1.4, tmp)
        per_frame("adk_dims_excerpt.dcd", [data("adk/adk_dims_excerpt.dcd")] + top, (3,), 0.0, tmp)
        if shared("adk/adk_dims.dcd"):
            per_frame("adk_dims.dcd", [shared("adk/adk_dims.dcd")] + top, (1, 49, 98), 1.4, tmp)
            per_frame("adk_dims.dcd", [shared("adk/adk_dims.dcd")] + top, (25,), 0.0, tmp)
        else:
            skipped("tracks along the full 98-frame adk_dims.dcd against GUDHI")
        nmr = [data("odd/nmr_neopetrosiamide.pdb")]
        per_frame("NMR", nmr, (1, 12, 24), 0.0, tmp)
        per_frame("NMR", nmr, (5,), 1.4, tmp)
        if shared("chk1/fpocket-mdpocket-input.txt"):
            per_frame("CHK1 list", [shared("chk1/fpocket-mdpocket-input.txt")], (1, 4, 10), 1.4, tmp)
        else:
            skipped("tracks along the ten-structure CHK1 list against GUDHI")
        rigid(tmp)
        mdpocket(tmp)
    sys.exit(report())
