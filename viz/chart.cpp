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
#include <cstring>
#include <string>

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
void zero_creation_date(const char *path)
{
    FILE *f = std::fopen(path, "r+b");
    if (!f)
        return;
    std::string buf;
    char chunk[65536];
    size_t got;
    while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0)
        buf.append(chunk, got);
    for (size_t at = buf.find("CreationDate"); at != std::string::npos;
         at = buf.find("CreationDate", at + 1)) {
        for (size_t i = at; i < buf.size() && buf[i] != '\n' && buf[i] != ')'; i++)
            if (buf[i] >= '0' && buf[i] <= '9') {
                buf[i] = '0';
            } else if (i > at + 13 && std::isalpha((unsigned char)buf[i]) && buf[i] != 'D') {
                buf[i] = 'x';
            }
    }
    std::rewind(f);
    std::fwrite(buf.data(), 1, buf.size(), f);
    std::fclose(f);
}

// Writes the window as SVG or PDF through GL2PS (text as text, so that an
// SVG reader finds the legend's labels).
void export_vector(vtkRenderWindow *win, int format, const char *path)
{
    std::string prefix(path);
    prefix.resize(prefix.size() - 4);  // GL2PS appends .svg / .pdf itself
    vtkNew<vtkGL2PSExporter> exp;
    exp->SetRenderWindow(win);
    exp->SetFilePrefix(prefix.c_str());
    if (format == MM_PLOT_SVG)
        exp->SetFileFormatToSVG();
    else
        exp->SetFileFormatToPDF();
    exp->CompressOff();
    exp->SetSortToOff();
    exp->DrawBackgroundOn();
    exp->TextAsPathOff();
    exp->Write();
    zero_creation_date(path);
}

} // namespace

// Renders the stack on display d.  The view's interactor is dropped: a
// render would initialise it, and VTK 9.1 keeps initialised X interactors in
// a static list that a later event loop walks after they are gone.
static int render_stack(const mm_plot *plots, size_t n, Display *d, int format,
                        const char *path, unsigned char *rgba, mm_err *err)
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
        export_vector(win, format, path);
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

extern "C" int mm_plot_stack(const mm_plot *plots, size_t n, int format, const char *path,
                             unsigned char *rgba, mm_err *err)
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
            rc = render_stack(plots, n, d, format, path, rgba, err);
        } catch (...) {
            XCloseDisplay(d);
            throw;
        }
        XCloseDisplay(d);
        return rc;
    });
}

extern "C" int mm_plot_lines(const mm_plot *p, unsigned char *rgba, mm_err *err)
{
    return mm_plot_stack(p, 1, MM_PLOT_RASTER, nullptr, rgba, err);
}
