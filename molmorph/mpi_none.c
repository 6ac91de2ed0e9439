/* molmorph/mpi_none.c — molmorph/mpi_track.h built without MPI: every run
 * is serial (make MPI=1 builds molmorph/mpi_track.c instead). */
#include "molmorph/mpi_track.h"

int mm_cli_mpi_start(mm_cli_mpi **out, mm_err *err)
{
    (void)err;
    *out = NULL;
    return MM_OK;
}

int mm_cli_mpi_rank(const mm_cli_mpi *m)
{
    (void)m;
    return 0;
}

int mm_cli_mpi_size(const mm_cli_mpi *m)
{
    (void)m;
    return 1;
}

int mm_cli_mpi_chunk(void *ctx, mm_source *src, size_t k0, size_t n, const mm_policy *policy,
                     mm_tracking_frame *out, mm_err *err)
{
    return mm_source_track_chunk(ctx, src, k0, n, policy, out, err);
}

int mm_cli_mpi_work(mm_cli_mpi *m, mm_source *src, const mm_policy *policy,
                    const mm_err *open_err, mm_err *err)
{
    (void)m, (void)src, (void)policy, (void)open_err;
    return mm_err_set(err, MM_EINVAL, "built without MPI");
}

void mm_cli_mpi_end(mm_cli_mpi *m)
{
    (void)m;
}
