// viz/chart.cpp — line charts behind viz/chart.h, drawn by vtkChartXY in
// an off-screen vtkContextView on a display opened by viz/display.cpp.
#include "core/guard.hpp"
#include "viz/chart.h"
#include "viz/display.hpp"

#include <X11/Xlib.h>

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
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

} // namespace

// Renders the chart on display d.  The view's interactor is dropped: a
// render would initialise it, and VTK 9.1 keeps initialised X interactors in
// a static list that a later event loop walks after they are gone.
static int render_plot(const mm_plot *p, Display *d, unsigned char *rgba,
                       mm_err *err)
{
    vtkNew<vtkContextView> view;
    vtkRenderWindow *win = view->GetRenderWindow();
    win->SetInteractor(nullptr);
    win->SetDisplayId(d);
    win->SetOffScreenRendering(1);
    win->SetMultiSamples(0);
    win->SetSize(p->width, p->height);
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    vtkNew<vtkChartXY> chart;
    view->GetScene()->AddItem(chart);
    double lw = p->line_width > 0 ? p->line_width : 2.0;
    for (size_t i = 0; i < p->n_series; i++)
        add_series(chart, p->series[i], i, lw);
    style_axis(chart->GetAxis(vtkAxis::BOTTOM), p->x_title);
    style_axis(chart->GetAxis(vtkAxis::LEFT), p->y_title);
    if (p->x_integer) {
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
    chart->SetShowLegend(true);
    chart->GetLegend()->GetLabelProperties()->SetFontSize(14);
    win->Render();
    int rc = grab_rgba(win, p->width, p->height, rgba, "plot", err);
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

extern "C" int mm_plot_lines(const mm_plot *p, unsigned char *rgba, mm_err *err)
{
    return guarded(err, "plot", [&]() -> int {
        int rc = check_plot(p, err);
        if (rc != MM_OK)
            return rc;
        if (!rgba)
            return mm_err_set(err, MM_EINVAL, "plot: no output buffer");
        Display *d = open_display("plot", err);
        if (!d)
            return err ? err->code : MM_EUNSUP;
        try {
            rc = render_plot(p, d, rgba, err);
        } catch (...) {
            XCloseDisplay(d);
            throw;
        }
        XCloseDisplay(d);
        return rc;
    });
}
