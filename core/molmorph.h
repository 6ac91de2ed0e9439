/* core/molmorph.h — the molmorph library's one public header.
 *
 * Installed as <prefix>/include/molmorph/molmorph.h, with the headers it
 * includes beside it under core/ and formats/; compile with
 * `pkg-config --cflags molmorph` and include <molmorph.h>.  These headers
 * are the API: every function they declare is exported by libmolmorph.so
 * (MM_API, core/api.h); nothing else is.  They are C11 and C++17 alike.
 *
 * Conventions of every function (each header gives the details):
 *  - Status: an int from core/err.h (MM_OK on success); on failure the
 *    caller's mm_err (may be NULL) holds a one-line message.  The library
 *    never prints and never exits.
 *  - Ownership: what a _create/_read/_open/_compute returns through an
 *    out-parameter is the caller's, set only on success, and released by
 *    the matching _free/_close (which accepts NULL).  Input arrays are
 *    borrowed for the call unless a header says the result keeps them.
 *  - Units: lengths and coordinates in Å, areas in Å², volumes in Å³,
 *    angles in degrees; coordinates are packed x y z triples.
 *  - Indices (atoms, spheres, frames, voids, tracks, levels) are 0-based,
 *    except where a header says 1-based (PDB models, CLI-facing numbers).
 */
#ifndef MM_CORE_MOLMORPH_H
#define MM_CORE_MOLMORPH_H

#include "core/api.h"
#include "core/version.h"
#include "core/err.h"

#include "core/alloc.h"
#include "core/align.h"
#include "core/alpha.h"
#include "core/atomsel.h"
#include "core/bonds.h"
#include "core/build.h"
#include "core/clock.h"
#include "core/domains.h"
#include "core/elements.h"
#include "core/geomorph.h"
#include "core/hierarchy.h"
#include "core/interp.h"
#include "core/kdtree.h"
#include "core/lap.h"
#include "core/match.h"
#include "core/mol.h"
#include "core/morph.h"
#include "core/morph_chain.h"
#include "core/msvol.h"
#include "core/particles.h"
#include "core/quality.h"
#include "core/pbc.h"
#include "core/persist.h"
#include "core/pockets.h"
#include "core/select.h"
#include "core/seqalign.h"
#include "core/spheres.h"
#include "core/topology.h"
#include "core/track.h"
#include "core/tracking.h"
#include "core/tunnels.h"
#include "core/voids.h"

#include "formats/cif.h"
#include "formats/dcd.h"
#include "formats/gro.h"
#include "formats/lines.h"
#include "formats/outfile.h"
#include "formats/pairs.h"
#include "formats/pdb.h"
#include "formats/psf.h"
#include "formats/read.h"
#include "formats/report.h"
#include "formats/report_tunnels.h"
#include "formats/source.h"
#include "formats/source_track.h"
#include "formats/traj.h"
#include "formats/trr.h"
#include "formats/write.h"
#include "formats/xtc.h"
#include "formats/xyz.h"

#endif
