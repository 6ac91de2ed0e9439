/* molmorph/scene_script.h — viewer scripts beside the outputs of morph,
 * voids and track (--pymol OUT.pml, --chimerax OUT.cxc).
 *
 * A scene names up to three files the command has written or read: the
 * structure (the protein's atoms, a multi-model file playing as states, or
 * the topology of a trajectory), a trajectory (DCD, XTC or TRR) loaded onto
 * it, and the cavity pseudo-atoms (residue VOI, radius in the B-factor
 * column, occupancy 0 where a track is absent; one model per frame).  The
 * script refers to each by its path relative to the script, so the script
 * works when moved together with its files.
 *
 * Ownership: the scene's strings belong to the caller; nothing is kept. */
#ifndef MM_MOLMORPH_SCENE_SCRIPT_H
#define MM_MOLMORPH_SCENE_SCRIPT_H

#include <stdio.h>

#include "core/err.h"

typedef enum mm_scene_viewer { MM_SCENE_PYMOL, MM_SCENE_CHIMERAX } mm_scene_viewer;

typedef struct mm_scene {
    const char *what;       /* what made it ("molmorph track adk.dcd"), for a comment */
    const char *structure;  /* protein atoms (PDB/mmCIF), or NULL */
    const char *trajectory; /* frames loaded onto structure (DCD/XTC/TRR), or NULL */
    const char *cavities;   /* VOI pseudo-atoms, one model per frame, or NULL */
    int cavities_inside;    /* the pseudo-atoms are residues VOI of structure (voids --pdb) */
} mm_scene;

/* Writes the script for viewer v to f; script is the path the script will
 * have (the base of the relative paths; its folder must exist, as must those
 * of the scene's files).  MM_EINVAL when a path holds a character the
 * viewer's command line would split on. */
int mm_cli_scene_print(FILE *f, mm_scene_viewer v, const mm_scene *s, const char *script,
                   mm_err *err);

/* Writes the script to path through the CLI's atomic outputs (molmorph/cli.h:
 * a temporary renamed into place when the command succeeds). */
int mm_cli_scene_write(const char *path, mm_scene_viewer v, const mm_scene *s, mm_err *err);

/* "--pymol" / "--chimerax" need a file, not stdout: 0, or prints the usage
 * error for cmd and returns the CLI's usage exit code. */
int mm_cli_scene_check(const char *cmd, const char *pymol, const char *chimerax);

#endif
