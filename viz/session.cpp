// viz/session.cpp — the interactive window behind viz/session.h: VTK's
// X interactor with a trackball camera, clicks that pick spheres, two
// sliders, a repeating timer and a scripted event list.  It reaches the
// scene through viz/scene_impl.hpp.
#include "core/guard.hpp"
#include "viz/session.h"
#include "viz/scene_impl.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkSliderRepresentation2D.h>
#include <vtkSliderWidget.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using mm_core::guarded;

namespace {

const char kHelp[] =
    "molmorph viewer\n"
    "  left drag      rotate\n"
    "  right drag     zoom (also the mouse wheel)\n"
    "  middle drag    pan (also shift + left drag)\n"
    "  left click     pick a sphere\n"
    "  r              reset the view\n"
    "  h              this help\n"
    "  q, Escape      close the window\n";

struct Session {
    mm_scene *s = nullptr;
    const mm_interact *cb = nullptr;
    vtkRenderWindowInteractor *iren = nullptr;
    vtkSliderWidget *time_w = nullptr, *lod_w = nullptr;
    std::vector<std::string> script;
    size_t next = 0;
    int script_timer = -1, tick_timer = -1;
    bool done = false;

    void finish(int rc)
    {
        if (rc != 0 && !done) {
            done = true;
            iren->TerminateApp();
        }
    }
    void after(int rc)
    {
        finish(rc);
        if (done)
            return;
        mm_viz::scene_rerender(s);
    }
    void help()
    {
        std::string text = kHelp;
        if (cb->help)
            text += cb->help;
        if (cb->on_help)
            cb->on_help(cb->user, text.c_str());
    }
    void key(const char *sym);
    void click(int x, int y);
};

void Session::key(const char *sym)
{
    if (!sym || done)
        return;
    std::string k = sym;
    if (k == "q" || k == "Q" || k == "Escape") {
        finish(1);
    } else if (k == "h" || k == "H") {
        help();
    } else if (k == "r" || k == "R") {
        mm_viz::scene_reset_view(s);
        mm_viz::scene_window(s)->Render();
    } else if (cb->on_key) {
        after(cb->on_key(cb->user, s, sym));
    }
}

void Session::click(int x, int y)
{
    int layer = -1;
    size_t index = 0;
    if (done || !cb->on_pick || !mm_viz::scene_pick_at(s, x + 0.5, y + 0.5, &layer, &index))
        return;
    after(cb->on_pick(cb->user, s, layer, index));
}

// Trackball camera without VTK's one-letter shortcuts (w, s, e, 3, ...): keys
// go to the session; a press and release within 3 pixels is a click.
class MMStyle : public vtkInteractorStyleTrackballCamera
{
public:
    static MMStyle *New();
    vtkTypeMacro(MMStyle, vtkInteractorStyleTrackballCamera);
    Session *session = nullptr;

    void OnChar() override {}
    void OnKeyPress() override { session->key(this->Interactor->GetKeySym()); }
    void OnLeftButtonDown() override
    {
        this->Interactor->GetEventPosition(this->press_);
        this->Superclass::OnLeftButtonDown();
    }
    void OnLeftButtonUp() override
    {
        int pos[2];
        this->Interactor->GetEventPosition(pos);
        this->Superclass::OnLeftButtonUp();
        if (std::abs(pos[0] - press_[0]) <= 3 && std::abs(pos[1] - press_[1]) <= 3)
            session->click(pos[0], pos[1]);
    }

protected:
    MMStyle() = default;
    ~MMStyle() override = default;

private:
    int press_[2] = {0, 0};
    MMStyle(const MMStyle &) = delete;
    void operator=(const MMStyle &) = delete;
};
vtkStandardNewMacro(MMStyle);

void on_slider(vtkObject *caller, unsigned long, void *client, void *)
{
    Session *ss = static_cast<Session *>(client);
    vtkSliderWidget *w = static_cast<vtkSliderWidget *>(caller);
    double v = static_cast<vtkSliderRepresentation *>(w->GetRepresentation())
                   ->GetValue();
    if (w == ss->time_w && ss->cb->on_time)
        ss->after(ss->cb->on_time(ss->cb->user, ss->s, v));
    else if (w == ss->lod_w && ss->cb->on_lod)
        ss->after(ss->cb->on_lod(ss->cb->user, ss->s, v));
}

// One scripted event: a keysym, a click, or a slider move.
void run_token(Session &ss, const std::string &tok)
{
    vtkRenderWindowInteractor *iren = ss.iren;
    int x = 0, y = 0;
    double v = 0.0;
    if (sscanf(tok.c_str(), "pick:%d,%d", &x, &y) == 2) {
        int vy = mm_viz::scene_opts(ss.s).height - 1 - y;
        iren->SetEventInformation(x, vy, 0, 0, 0, 0);
        iren->InvokeEvent(vtkCommand::LeftButtonPressEvent, nullptr);
        iren->InvokeEvent(vtkCommand::LeftButtonReleaseEvent, nullptr);
    } else if ((sscanf(tok.c_str(), "time:%lf", &v) == 1 && ss.time_w) ||
               (sscanf(tok.c_str(), "lod:%lf", &v) == 1 && ss.lod_w)) {
        vtkSliderWidget *w = tok[0] == 't' ? ss.time_w : ss.lod_w;
        static_cast<vtkSliderRepresentation *>(w->GetRepresentation())->SetValue(v);
        w->InvokeEvent(vtkCommand::InteractionEvent, nullptr);
    } else {
        char code = tok.size() == 1 ? tok[0] : 0;
        iren->SetKeyEventInformation(0, 0, code, 1, tok.c_str());
        iren->InvokeEvent(vtkCommand::KeyPressEvent, nullptr);
        iren->InvokeEvent(vtkCommand::KeyReleaseEvent, nullptr);
    }
}

void on_timer(vtkObject *, unsigned long, void *client, void *call)
{
    Session *ss = static_cast<Session *>(client);
    int id = call ? *static_cast<int *>(call) : -1;
    if (ss->done)
        return;
    if (id == ss->script_timer) {
        // One tick after the last event (so that its render is shown), the
        // end of the script ends the session: a scripted run always exits.
        if (ss->next < ss->script.size()) {
            run_token(*ss, ss->script[ss->next++]);
        } else {
            ss->iren->DestroyTimer(ss->script_timer);
            ss->script_timer = -1;
            ss->finish(1);
        }
    } else if (id == ss->tick_timer && ss->cb->on_tick) {
        ss->after(ss->cb->on_tick(ss->cb->user, ss->s));
    }
}

vtkSmartPointer<vtkSliderWidget> make_slider(Session &ss, const char *title,
                                             double lo, double hi, double value,
                                             const double p1[2], const double p2[2])
{
    vtkNew<vtkSliderRepresentation2D> rep;
    rep->SetMinimumValue(lo);
    rep->SetMaximumValue(hi > lo ? hi : lo + 1.0);
    rep->SetValue(value);
    rep->SetTitleText(title);
    rep->GetPoint1Coordinate()->SetCoordinateSystemToNormalizedDisplay();
    rep->GetPoint1Coordinate()->SetValue(p1[0], p1[1]);
    rep->GetPoint2Coordinate()->SetCoordinateSystemToNormalizedDisplay();
    rep->GetPoint2Coordinate()->SetValue(p2[0], p2[1]);
    double fg = mm_viz::scene_opts(ss.s).background == MM_BG_BLACK ? 0.9 : 0.15;
    rep->GetTitleProperty()->SetColor(fg, fg, fg);
    rep->GetLabelProperty()->SetColor(fg, fg, fg);
    rep->GetTubeProperty()->SetColor(0.6, 0.6, 0.6);
    rep->GetSliderProperty()->SetColor(0.85, 0.35, 0.1);
    rep->SetSliderLength(0.02);
    rep->SetTubeWidth(0.006);
    auto w = vtkSmartPointer<vtkSliderWidget>::New();
    w->SetInteractor(ss.iren);
    w->SetRepresentation(rep);
    w->SetAnimationModeToJump();
    vtkNew<vtkCallbackCommand> cmd;
    cmd->SetCallback(on_slider);
    cmd->SetClientData(&ss);
    w->AddObserver(vtkCommand::InteractionEvent, cmd);
    w->EnabledOn();
    return w;
}

void split_script(const char *script, std::vector<std::string> &out)
{
    std::istringstream in(script ? script : "");
    std::string tok;
    while (in >> tok)
        out.push_back(tok);
}

int run_session(mm_scene *s, const mm_interact *cb)
{
    vtkRenderWindow *win = mm_viz::scene_window(s);
    Session ss;
    ss.s = s;
    ss.cb = cb;
    split_script(cb->script, ss.script);
    vtkNew<vtkRenderWindowInteractor> iren;
    vtkNew<MMStyle> style;
    style->session = &ss;
    ss.iren = iren;
    iren->SetRenderWindow(win);
    iren->SetInteractorStyle(style);
    win->SetWindowName(cb->title ? cb->title : "molmorph");
    iren->Initialize();
    static const double t1[2] = {0.15, 0.07}, t2[2] = {0.85, 0.07};
    static const double l1[2] = {0.9, 0.25}, l2[2] = {0.9, 0.8};
    vtkSmartPointer<vtkSliderWidget> tw, lw;
    if (cb->on_time)
        ss.time_w = tw = make_slider(ss, "time", cb->time_min, cb->time_max,
                                     cb->time_value, t1, t2);
    if (cb->on_lod)
        ss.lod_w = lw = make_slider(ss, "LOD", cb->lod_min, cb->lod_max,
                                    cb->lod_value, l1, l2);
    vtkNew<vtkCallbackCommand> timer;
    timer->SetCallback(on_timer);
    timer->SetClientData(&ss);
    iren->AddObserver(vtkCommand::TimerEvent, timer);
    if (cb->script)
        ss.script_timer = iren->CreateRepeatingTimer(30);
    if (cb->on_tick && cb->tick_ms > 0)
        ss.tick_timer = iren->CreateRepeatingTimer((unsigned long)cb->tick_ms);
    mm_viz::scene_set_sliders_widgets(s, tw, lw);
    win->Render();
    iren->Start();
    mm_viz::scene_set_sliders_widgets(s, nullptr, nullptr);
    if (tw)
        tw->EnabledOff();
    if (lw)
        lw->EnabledOff();
    if (ss.script_timer >= 0)
        iren->DestroyTimer(ss.script_timer);
    if (ss.tick_timer >= 0)
        iren->DestroyTimer(ss.tick_timer);
    win->Finalize();
    win->SetInteractor(nullptr);
    return MM_OK;
}

} // namespace

extern "C" {

void mm_interact_default(mm_interact *cb)
{
    memset(cb, 0, sizeof *cb);
    cb->time_max = 1.0;
    cb->lod_max = 1.0;
}

void mm_scene_set_sliders(mm_scene *s, double time, double lod)
{
    vtkSliderWidget *w[2] = {nullptr, nullptr};
    if (s)
        mm_viz::scene_sliders_widgets(s, &w[0], &w[1]);
    double v[2] = {time, lod};
    try {
        for (int i = 0; i < 2; i++)
            if (w[i] && std::isfinite(v[i]))
                static_cast<vtkSliderRepresentation *>(w[i]->GetRepresentation())
                    ->SetValue(v[i]);
    } catch (...) {
        // A slider that cannot move is not worth failing a callback for.
    }
}

int mm_scene_interact(mm_scene *s, const mm_interact *cb, mm_err *err)
{
    return guarded(err, "scene: interact", [&]() -> int {
        mm_interact none;
        mm_interact_default(&none);
        if (!s)
            return mm_err_set(err, MM_EINVAL, "scene: interact: no scene");
        if (mm_viz::scene_opts(s).offscreen)
            return mm_err_set(err, MM_EINVAL, "scene: interact: the scene was "
                              "created off screen (set opts.offscreen = 0)");
        int rc = mm_viz::scene_prepare(s, err);
        if (rc != MM_OK)
            return rc;
        return run_session(s, cb ? cb : &none);
    });
}

} // extern "C"
