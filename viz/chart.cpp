// viz/chart.cpp — line charts behind viz/chart.h, drawn by vtkChartXY in
// an off-screen vtkContextView on a display opened by viz/display.cpp.
#include "core/guard.hpp"
#include "viz/chart.h"
#include "viz/display.hpp"

#include <X11/Xlib.h>

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkGL2PSExporter.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkRect.h>
#include <vtkPlot.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

#include "viz/palette.h"

using mm_viz::grab_rgba;
using mm_core::guarded;
using mm_viz::open_display;

namespace {

int check_plot(const mm_plot *p, mm_err *err)
{
    if (!p || p->width < 50 || p->height < 50 || p->width > 16384 ||
        p->height > 16384)
        return mm_err_set(err, MM_EINVAL, "plot: size out of range");
    if (p->n_series == 0 || !p->series)
        return mm_err_set(err, MM_EEMPTY, "plot: no series");
    for (size_t i = 0; i < p->n_series; i++) {
        const mm_plot_series &sr = p->series[i];
        if (sr.n == 0 || !sr.x || !sr.y)
            return mm_err_set(err, MM_EEMPTY, "plot: series %zu is empty", i);
        for (size_t j = 0; j < sr.n; j++)
            if (!std::isfinite(sr.x[j]) || !std::isfinite(sr.y[j]))
                return mm_err_set(err, MM_EINVAL, "plot: series %zu point %zu "
                                  "is not finite", i, j);
    }
    return MM_OK;
}

void add_series(vtkChartXY *chart, const mm_plot_series &sr, size_t i,
                double width)
{
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> x, y;
    std::string name = sr.name && *sr.name ? sr.name : "series " + std::to_string(i + 1);
    x->SetName("x");
    y->SetName(name.c_str());
    x->SetNumberOfTuples((vtkIdType)sr.n);
    y->SetNumberOfTuples((vtkIdType)sr.n);
    for (size_t j = 0; j < sr.n; j++) {
        x->SetValue((vtkIdType)j, sr.x[j]);
        y->SetValue((vtkIdType)j, sr.y[j]);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    unsigned char c[3];
    if (sr.rgb)
        memcpy(c, sr.rgb, 3);
    else
        mm_palette_category(i, c);
    vtkPlot *line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    line->SetColor(c[0], c[1], c[2], 255);
    line->SetWidth((float)width);
    line->SetLabel(name);
}

void style_axis(vtkAxis *axis, const char *title)
{
    axis->SetTitle(title ? title : "");
    axis->GetTitleProperties()->SetFontSize(16);
    axis->GetTitleProperties()->BoldOn();
    axis->GetLabelProperties()->SetFontSize(13);
}

// Custom ticks at whole numbers (mm_plot_integer_ticks), labelled as
// integers, so that a count axis never shows 0.5.
void integer_ticks(vtkAxis *axis, double lo, double hi)
{
    double t[16];
    size_t n = mm_plot_integer_ticks(lo, hi, t, 16);
    vtkNew<vtkDoubleArray> pos;
    vtkNew<vtkStringArray> labels;
    for (size_t i = 0; i < n && i < 16; i++) {
        char buf[32];
        snprintf(buf, sizeof buf, "%.0f", t[i]);
        pos->InsertNextValue(t[i]);
        labels->InsertNextValue(buf);
    }
    if (pos->GetNumberOfTuples() > 0)
        axis->SetCustomTickPositions(pos, labels);
}

void y_range(const mm_plot *p, double *lo, double *hi)
{
    *lo = HUGE_VAL;
    *hi = -HUGE_VAL;
    for (size_t i = 0; i < p->n_series; i++)
        for (size_t j = 0; j < p->series[i].n; j++) {
            *lo = std::min(*lo, p->series[i].y[j]);
            *hi = std::max(*hi, p->series[i].y[j]);
        }
}

void x_range(const mm_plot *p, double *lo, double *hi)
{
    *lo = HUGE_VAL;
    *hi = -HUGE_VAL;
    for (size_t i = 0; i < p->n_series; i++)
        for (size_t j = 0; j < p->series[i].n; j++) {
            *lo = std::min(*lo, p->series[i].x[j]);
            *hi = std::max(*hi, p->series[i].x[j]);
        }
}

// Structure names as the bottom axis's tick labels, at x = 1..n (at most
// 12 of them shown, evenly spaced, so that they do not overprint).
void name_ticks(vtkAxis *axis, const mm_plot *p)
{
    vtkNew<vtkDoubleArray> pos;
    vtkNew<vtkStringArray> labels;
    size_t step = (p->n_x_labels + 11) / 12;
    for (size_t i = 0; i < p->n_x_labels; i += step ? step : 1) {
        pos->InsertNextValue((double)(i + 1));
        labels->InsertNextValue(p->x_labels[i] ? p->x_labels[i] : "");
    }
    axis->SetCustomTickPositions(pos, labels);
}

// One chart of the stack, placed at rect (pixels from the bottom left).
void build_chart(vtkChartXY *chart, const mm_plot *p, const vtkRectf &rect)
{
    chart->SetAutoSize(false);
    chart->SetSize(rect);
    double lw = p->line_width > 0 ? p->line_width : 2.0;
    for (size_t i = 0; i < p->n_series; i++)
        add_series(chart, p->series[i], i, lw);
    style_axis(chart->GetAxis(vtkAxis::BOTTOM), p->x_title);
    style_axis(chart->GetAxis(vtkAxis::LEFT), p->y_title);
    if (p->x_labels && p->n_x_labels) {
        name_ticks(chart->GetAxis(vtkAxis::BOTTOM), p);
    } else if (p->x_integer) {
        double lo, hi;
        x_range(p, &lo, &hi);
        integer_ticks(chart->GetAxis(vtkAxis::BOTTOM), lo, hi);
    }
    if (p->y_integer) {
        double lo, hi;
        y_range(p, &lo, &hi);
        integer_ticks(chart->GetAxis(vtkAxis::LEFT), std::floor(lo), std::ceil(hi));
    }
    if (p->title) {
        chart->SetTitle(p->title);
        chart->GetTitleProperties()->SetFontSize(18);
    }
    // Outside the data: not inline, to the right of the plot area, which the
    // chart shrinks to make room (the legend covered lines otherwise).
    chart->SetShowLegend(true);
    vtkChartLegend *legend = chart->GetLegend();
    legend->SetInline(false);
    legend->SetHorizontalAlignment(vtkChartLegend::RIGHT);
    legend->SetVerticalAlignment(vtkChartLegend::TOP);
    legend->GetLabelProperties()->SetFontSize(14);
}

// GL2PS stamps its output with the time; the digits of that stamp become
// zeros (same length, so a PDF's byte offsets hold), so that the same input
// gives the same bytes.
void zero_creation_date(std::string &buf)
{
    for (size_t at = buf.find("CreationDate"); at != std::string::npos;
         at = buf.find("CreationDate", at + 1)) {
        for (size_t i = at; i < buf.size() && buf[i] != '\n' && buf[i] != ')'; i++)
            if (buf[i] >= '0' && buf[i] <= '9') {
                buf[i] = '0';
            } else if (i > at + 13 && std::isalpha((unsigned char)buf[i]) && buf[i] != 'D') {
                buf[i] = 'x';
            }
    }
}

// GL2PS reports no write error (it writes through its own FILE and VTK
// drops gl2psEndPage's status), so a short file is caught by its end: an
// SVG closes with </svg>, a PDF with %%EOF.
bool read_complete(const std::string &path, int format, std::string &buf)
{
    FILE *f = std::fopen(path.c_str(), "rb");
    if (!f)
        return false;
    char chunk[65536];
    size_t got;
    while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0)
        buf.append(chunk, got);
    bool ok = !std::ferror(f);
    std::fclose(f);
    const char *tail = format == MM_PLOT_SVG ? "</svg>" : "%%EOF";
    size_t at = buf.rfind(tail);
    return ok && at != std::string::npos && buf.size() - at < 64;
}

// Where GL2PS may write: the outfile's own temporary when it ends in the
// right extension (GL2PS appends it to a prefix), else (a device, a FIFO, a
// link to a differently named file) a scratch file in TMPDIR whose bytes are
// then copied through the outfile.  The hooks hear of the scratch file, so
// the CLI's signal cleanup removes it too.
std::string scratch_for(const mm_outfile &of, const char *ext, const mm_outfile_hooks *hooks,
                        bool *own, mm_err *err)
{
    std::string t = of.tmp ? of.tmp : "";
    *own = false;
    if (t.size() > 4 && t.compare(t.size() - 4, 4, ext) == 0)
        return t;
    const char *dir = std::getenv("TMPDIR");
    std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/mm_plot-XXXXXX" + ext;
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    int fd = mkstemps(name.data(), 4);
    if (fd < 0) {
        mm_err_set(err, MM_EIO, "%s: cannot create: %s", of.name, std::strerror(errno));
        return "";
    }
    close(fd);
    if (hooks && hooks->created)
        hooks->created(hooks->ctx, name.data(), of.target);
    *own = true;
    return name.data();
}

void drop_scratch(const std::string &s, const mm_outfile_hooks *hooks)
{
    unlink(s.c_str());
    if (hooks && hooks->removed)
        hooks->removed(hooks->ctx, s.c_str());
}

// Writes the window as SVG or PDF through GL2PS (text as text, so that an
// SVG reader finds the legend's labels), atomically by formats/outfile.h:
// the bytes land in a temporary beside the target, renamed onto it only
// once complete.
int export_vector(vtkRenderWindow *win, int format, const char *path,
                  const mm_outfile_hooks *hooks, mm_err *err)
{
    const char *ext = format == MM_PLOT_SVG ? ".svg" : ".pdf";
    mm_outfile of;
    int rc = mm_outfile_open(path, 1, hooks, &of, err);
    if (rc)
        return rc;
    bool own = false;
    std::string scratch = scratch_for(of, ext, hooks, &own, err);
    if (scratch.empty()) {
        mm_outfile_discard(&of);
        return MM_EIO;
    }
    vtkNew<vtkGL2PSExporter> exp;
    exp->SetRenderWindow(win);
    exp->SetFilePrefix(scratch.substr(0, scratch.size() - 4).c_str());
    if (format == MM_PLOT_SVG)
        exp->SetFileFormatToSVG();
    else
        exp->SetFileFormatToPDF();
    exp->CompressOff();
    exp->SetSortToOff();
    exp->DrawBackgroundOn();
    exp->TextAsPathOff();
    exp->Write();
    std::string buf;
    bool ok = read_complete(scratch, format, buf);
    if (own)
        drop_scratch(scratch, hooks);
    if (!ok) {
        mm_outfile_discard(&of);
        return mm_err_set(err, MM_EIO, "%s: write error: the vector export is incomplete",
                          path);
    }
    zero_creation_date(buf);
    // Over GL2PS's own bytes (same length) when it wrote the temporary itself.
    rc = mm_outfile_write(&of, buf.data(), buf.size(), err);
    if (rc) {
        mm_outfile_discard(&of);
        return rc;
    }
    return mm_outfile_commit(&of, err);
}

} // namespace

// Renders the stack on display d.  The view's interactor is dropped: a
// render would initialise it, and VTK 9.1 keeps initialised X interactors in
// a static list that a later event loop walks after they are gone.
static int render_stack(const mm_plot *plots, size_t n, Display *d, int format,
                        const char *path, const mm_outfile_hooks *hooks, unsigned char *rgba,
                        mm_err *err)
{
    int w = plots[0].width, h = 0;
    for (size_t i = 0; i < n; i++)
        h += plots[i].height;
    vtkNew<vtkContextView> view;
    vtkRenderWindow *win = view->GetRenderWindow();
    win->SetInteractor(nullptr);
    win->SetDisplayId(d);
    win->SetOffScreenRendering(1);
    win->SetMultiSamples(0);
    win->SetSize(w, h);
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    int top = h;
    for (size_t i = 0; i < n; i++) {
        vtkNew<vtkChartXY> chart;
        top -= plots[i].height;
        build_chart(chart, &plots[i], vtkRectf(0.0f, (float)top, (float)w,
                                               (float)plots[i].height));
        view->GetScene()->AddItem(chart);
    }
    win->Render();
    int rc = MM_OK;
    if (format == MM_PLOT_RASTER)
        rc = grab_rgba(win, w, h, rgba, "plot", err);
    else
        rc = export_vector(win, format, path, hooks, err);
    win->Finalize();
    return rc;
}

extern "C" size_t mm_plot_integer_ticks(double lo, double hi, double *ticks, size_t max)
{
    if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi))
        return 0;
    double step = 1.0;
    for (int k = 0; (hi - lo) / step > 11.0 && k < 60; k++)
        step *= (k % 3 == 1) ? 2.5 : 2.0;
    size_t n = 0;
    for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9; t += step, n++)
        if (n < max)
            ticks[n] = t;
    return n;
}

static int check_vector(int format, const char *path, mm_err *err)
{
    if (format == MM_PLOT_RASTER)
        return MM_OK;
    const char *ext = format == MM_PLOT_SVG ? ".svg" : ".pdf";
    size_t len = path ? strlen(path) : 0;
    if (format != MM_PLOT_SVG && format != MM_PLOT_PDF)
        return mm_err_set(err, MM_EINVAL, "plot: unknown format %d", format);
    if (len <= 4 || strcmp(path + len - 4, ext))
        return mm_err_set(err, MM_EINVAL, "plot: a vector path must end in %s", ext);
    return MM_OK;
}

extern "C" int mm_plot_stack_h(const mm_plot *plots, size_t n, int format, const char *path,
                               const mm_outfile_hooks *hooks, unsigned char *rgba, mm_err *err)
{
    return guarded(err, "plot", [&]() -> int {
        int rc = n && plots ? MM_OK : mm_err_set(err, MM_EEMPTY, "plot: no charts");
        for (size_t i = 0; i < n && !rc; i++)
            rc = check_plot(&plots[i], err);
        if (!rc)
            rc = check_vector(format, path, err);
        if (!rc && format == MM_PLOT_RASTER && !rgba)
            rc = mm_err_set(err, MM_EINVAL, "plot: no output buffer");
        if (rc != MM_OK)
            return rc;
        Display *d = open_display("plot", err);
        if (!d)
            return err ? err->code : MM_EUNSUP;
        try {
            rc = render_stack(plots, n, d, format, path, hooks, rgba, err);
        } catch (...) {
            XCloseDisplay(d);
            throw;
        }
        XCloseDisplay(d);
        return rc;
    });
}

extern "C" int mm_plot_stack(const mm_plot *plots, size_t n, int format, const char *path,
                             unsigned char *rgba, mm_err *err)
{
    return mm_plot_stack_h(plots, n, format, path, nullptr, rgba, err);
}

extern "C" int mm_plot_lines(const mm_plot *p, unsigned char *rgba, mm_err *err)
{
    return mm_plot_stack(p, 1, MM_PLOT_RASTER, nullptr, rgba, err);
}
