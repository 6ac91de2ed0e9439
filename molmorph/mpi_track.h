/* molmorph/mpi_track.h — `mpirun -np N molmorph track ...`: the frames'
 * blocks (MM_SOURCE_TRACK_CHUNK frames each) are analysed round-robin by
 * the ranks (block b by rank b mod N), sent to rank 0 as flat byte
 * buffers in block order, and linked and written there exactly as a
 * serial run does, so the outputs are the same bytes.
 *
 * A plain C interface with no MPI type in it: molmorph/mpi_track.c
 * implements it with Open MPI (make MPI=1), molmorph/mpi_none.c without
 * (mm_cli_mpi_start then always gives NULL, the serial run).  The handle
 * is the caller's (mm_cli_mpi_end frees it and finalizes MPI). */
#ifndef MM_MPI_TRACK_H
#define MM_MPI_TRACK_H

#include <stddef.h>

#include "core/err.h"
#include "core/select.h"
#include "formats/source.h"
#include "formats/source_track.h"

typedef struct mm_cli_mpi mm_cli_mpi;

/* Joins the MPI job when the process was started by mpirun (*out set),
 * else sets *out to NULL (a serial run).  Errors: MM_EIO (MPI failed). */
int mm_cli_mpi_start(mm_cli_mpi **out, mm_err *err);

/* This process's rank (0 writes the outputs) and the number of ranks. */
int mm_cli_mpi_rank(const mm_cli_mpi *m);
int mm_cli_mpi_size(const mm_cli_mpi *m);

/* Rank 0's block analyser for mm_cli_track_stream_chunks (ctx: the
 * handle): its own blocks here, the others received from their ranks. */
int mm_cli_mpi_chunk(void *ctx, mm_source *src, size_t k0, size_t n, const mm_policy *policy,
                     mm_tracking_frame *out, mm_err *err);

/* A rank > 0: analyses the blocks rank 0 asks for, of src (NULL when it
 * failed to open; open_err then says why, and every block answers it),
 * until rank 0 says stop.  Analysis errors go to rank 0, which reports
 * them; the return is MM_OK but for MPI failures. */
int mm_cli_mpi_work(mm_cli_mpi *m, mm_source *src, const mm_policy *policy,
                    const mm_err *open_err, mm_err *err);

/* Rank 0: tells every other rank to stop and takes what they still send;
 * then, on every rank, finalizes MPI and frees m.  Accepts NULL. */
void mm_cli_mpi_end(mm_cli_mpi *m);

#endif
