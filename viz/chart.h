/* viz/chart.h — line charts rendered off screen through VTK's vtkChartXY
 * into RGBA8 buffers (the caller's: width*height*4 bytes, top row first).
 * Every array is borrowed for the duration of the call.  Needs an X display,
 * as viz/scene.h does.
 */
#ifndef MM_VIZ_CHART_H
#define MM_VIZ_CHART_H

#include <stddef.h>

#include "core/err.h"
#include "formats/outfile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Line charts, rendered off screen through vtkChartXY. */
typedef struct mm_plot_series {
    const char *name;           /* legend entry */
    size_t n;                   /* number of points, >= 1 */
    const double *x, *y;        /* n values each */
    const unsigned char *rgb;   /* NULL: categorical colour of its index */
} mm_plot_series;

typedef struct mm_plot {
    const char *title;          /* may be NULL */
    const char *x_title, *y_title;
    int width, height;          /* pixels */
    size_t n_series;
    const mm_plot_series *series;
    double line_width;          /* pixels; 0 means 2 */
    int x_integer;              /* 1: bottom-axis ticks at whole numbers only
                                   (frame numbers), at most about 12 */
    int y_integer;              /* 1: the same for the left axis (counts) */
    const char *const *x_labels; /* n_x_labels tick labels at x = 1..n (the
                                   structures of a list), or NULL */
    size_t n_x_labels;
} mm_plot;

/* Whole-number tick positions for an axis spanning [lo, hi]: a step of 1,
 * 2 or 5 times a power of ten that gives at most 12 ticks.  Writes up to
 * max of them to ticks and returns how many there are. */
size_t mm_plot_integer_ticks(double lo, double hi, double *ticks, size_t max);

/* Renders the chart (white background, axes with titles, legend) into rgba
 * (width*height*4 bytes, top row first).  The legend sits to the right of
 * the data area, never over it. */
int mm_plot_lines(const mm_plot *p, unsigned char *rgba, mm_err *err);

enum { MM_PLOT_RASTER = 0, MM_PLOT_SVG, MM_PLOT_PDF };

/* n charts stacked top to bottom in one picture, plots[0].width wide and
 * the sum of their heights high.  format MM_PLOT_RASTER fills rgba;
 * MM_PLOT_SVG or MM_PLOT_PDF writes vector output through VTK's GL2PS
 * exporter to path (which must end in .svg or .pdf; rgba unused). */
int mm_plot_stack(const mm_plot *plots, size_t n, int format, const char *path,
                  unsigned char *rgba, mm_err *err);

/* mm_plot_stack with hooks (may be NULL) for the vector file: it is written
 * by formats/outfile.h's rules (a temporary beside the target renamed onto
 * it once GL2PS's output is complete — it ends in </svg> or %%EOF — so a
 * failed or killed export leaves the old file or none; a device or FIFO
 * gets the bytes through a scratch file in TMPDIR). */
int mm_plot_stack_h(const mm_plot *plots, size_t n, int format, const char *path,
                    const mm_outfile_hooks *hooks, unsigned char *rgba, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
