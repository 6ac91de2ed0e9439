// viz/isosurf.cpp — the contour behind viz/isosurf.h: the field goes into a
// vtkImageData, vtkFlyingEdges3D (VTK's fastest single-pass marching-cubes
// variant) extracts the triangles with interpolated gradient normals, and
// the result is copied into plain arrays.
#include "core/guard.hpp"
#include "viz/isosurf.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <cstdlib>
#include <cstring>

namespace {

// Copies the filter's output into m (arrays malloc'd); false when out of memory.
bool copy_mesh(vtkPolyData *pd, mm_isosurf_mesh *m)
{
    vtkPoints *pts = pd->GetPoints();
    vtkDataArray *nrm = pd->GetPointData()->GetNormals();
    size_t np = pts ? (size_t)pts->GetNumberOfPoints() : 0;
    vtkCellArray *polys = pd->GetPolys();
    size_t nt = polys ? (size_t)polys->GetNumberOfCells() : 0;
    memset(m, 0, sizeof *m);
    if (np == 0 || nt == 0)
        return true;
    m->xyz = (double *)malloc(np * 3 * sizeof(double));
    m->normal = (double *)malloc(np * 3 * sizeof(double));
    m->tris = (size_t *)malloc(nt * 3 * sizeof(size_t));
    if (!m->xyz || !m->normal || !m->tris)
        return false;
    for (size_t i = 0; i < np; i++) {
        pts->GetPoint((vtkIdType)i, m->xyz + 3 * i);
        double n[3] = {0.0, 0.0, 1.0};
        if (nrm)
            nrm->GetTuple((vtkIdType)i, n);
        memcpy(m->normal + 3 * i, n, sizeof n);
    }
    vtkIdType npts;
    const vtkIdType *ids;
    size_t t = 0;
    polys->InitTraversal();
    while (polys->GetNextCell(npts, ids) && t < nt) {
        if (npts != 3)
            continue;
        for (int k = 0; k < 3; k++)
            m->tris[3 * t + (size_t)k] = (size_t)ids[k];
        t++;
    }
    m->np = np;
    m->nt = t;
    return true;
}

} // namespace

extern "C" {

int mm_isosurf_contour(int nx, int ny, int nz, const double origin[3], double spacing,
                       const float *values, double level, mm_isosurf_mesh *out, mm_err *err)
{
    return mm_core::guarded(err, "isosurface", [&]() -> int {
        if (nx < 2 || ny < 2 || nz < 2 || !(spacing > 0) || !values || !out)
            return mm_err_set(err, MM_EINVAL, "isosurface: bad grid %dx%dx%d", nx, ny, nz);
        size_t n = (size_t)nx * (size_t)ny * (size_t)nz;
        vtkNew<vtkImageData> img;
        img->SetDimensions(nx, ny, nz);
        img->SetOrigin(origin[0], origin[1], origin[2]);
        img->SetSpacing(spacing, spacing, spacing);
        vtkNew<vtkFloatArray> f;
        f->SetNumberOfTuples((vtkIdType)n);
        memcpy(f->GetPointer(0), values, n * sizeof(float));
        img->GetPointData()->SetScalars(f);
        vtkNew<vtkFlyingEdges3D> fe;
        fe->SetInputData(img);
        fe->SetValue(0, level);
        fe->ComputeNormalsOn();
        fe->ComputeGradientsOff();
        fe->ComputeScalarsOff();
        fe->Update();
        mm_isosurf_mesh m;
        if (!copy_mesh(fe->GetOutput(), &m)) {
            mm_isosurf_mesh_free(&m);
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        }
        *out = m;
        return MM_OK;
    });
}

void mm_isosurf_mesh_free(mm_isosurf_mesh *m)
{
    if (!m)
        return;
    free(m->xyz);
    free(m->normal);
    free(m->tris);
    memset(m, 0, sizeof *m);
}

} // extern "C"
