// viz/scene.cpp — the VTK adapter behind viz/scene.h.
//
// Spheres go through vtkOpenGLMoleculeMapper, whose OpenGL path draws each
// atom as a ray-cast sphere impostor (exact silhouette and depth) at about
// 15x the speed of glyphed sphere meshes in software GL.  It colours atoms
// from the periodic table; a small subclass swaps in our per-sphere RGB array
// after the base class has built its glyph data.  Radii come from the
// molecule's "radii" vertex array (CustomArrayRadius), so any sphere set —
// atoms, hierarchy nodes, void probes — can use it.
//
// The molecule mapper reports bounds padded by a fixed 3 Å, which would clip
// larger spheres, so the scene sets its own clipping range from the real
// sphere extents before every render (an observer on the renderer).
//
// The interactive session (viz/session.cpp) and the charts (viz/chart.cpp)
// live beside this file; viz/display.cpp opens the X display for all three.
#include "core/guard.hpp"
#include "viz/scene.h"
#include "viz/scene_impl.hpp"
#include "viz/display.hpp"

#include <vtkActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkDataSetAttributes.h>
#include <vtkFloatArray.h>
#include <vtkLight.h>
#include <vtkLightKit.h>
#include <vtkMath.h>
#include <vtkMolecule.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkOpenGLMoleculeMapper.h>
#include <vtkOpenGLSphereMapper.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkShaderProperty.h>
#include <vtkSliderWidget.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "viz/palette.h"

namespace {

const char *const kRadii = "radii";
const char *const kColours = "mm_rgb";

// The molecule mapper with our colours: after the base class has rebuilt the
// atom glyph data, add the per-sphere RGB array and make the impostor mapper
// use it directly instead of mapping atomic numbers through its table.
class MMMoleculeMapper : public vtkOpenGLMoleculeMapper
{
public:
    static MMMoleculeMapper *New();
    vtkTypeMacro(MMMoleculeMapper, vtkOpenGLMoleculeMapper);

protected:
    MMMoleculeMapper() = default;
    ~MMMoleculeMapper() override = default;

    void UpdateAtomGlyphPolyData() override
    {
        this->Superclass::UpdateAtomGlyphPolyData();
        vtkDataArray *rgb = this->GetInput()->GetVertexData()->GetArray(kColours);
        if (!rgb)
            return;
        this->AtomGlyphPolyData->GetPointData()->AddArray(rgb);
        this->FastAtomMapper->SelectColorArray(kColours);
        this->FastAtomMapper->SetColorModeToDirectScalars();
        this->FastAtomMapper->SetScalarModeToUsePointFieldData();
    }

private:
    MMMoleculeMapper(const MMMoleculeMapper &) = delete;
    void operator=(const MMMoleculeMapper &) = delete;
};
vtkStandardNewMacro(MMMoleculeMapper);

// vtkOpenGLSphereMapper's geometry shader draws each impostor on a triangle
// circumscribing the sphere's great circle facing the eye.  In perspective
// the silhouette is larger than that circle (the tangent cone from the eye
// meets the triangle's plane at radius r d / sqrt(d^2 - r^2)), so large or
// near spheres came out with three flattened sides.  This replacement emits
// the triangle grown by that factor and returns before the original one; the
// fragment shader still intersects the ray with the true sphere.
const char kSphereGS[] =
    "//VTK::Picking::Impl\n"
    "  {\n"
    "    float grow = 1.0;\n"
    "    if (cameraParallel == 0) {\n"
    "      float d2 = dot(centerVCGSOutput, centerVCGSOutput);\n"
    "      float r2 = radiusVCGSOutput * radiusVCGSOutput;\n"
    "      grow = d2 > 1.0001 * r2 ? sqrt(d2 / (d2 - r2)) : 100.0;\n"
    "    }\n"
    "    float rt = 1.001 * grow * radiusVCGSOutput;\n"
    "    vec2 corner[3] = vec2[3](vec2(-1.73205, -1.0), vec2(1.73205, -1.0),\n"
    "                             vec2(0.0, 2.0));\n"
    "    for (int k = 0; k < 3; k++) {\n"
    "      vertexVCGSOutput = gl_in[0].gl_Position + rt * corner[k].x * base1\n"
    "                         + rt * corner[k].y * base2;\n"
    "      gl_Position = VCDCMatrix * vertexVCGSOutput;\n"
    "      EmitVertex();\n"
    "    }\n"
    "    EndPrimitive();\n"
    "    return;\n"
    "  }\n";

enum { LAYER_SPHERES, LAYER_SKELETON, LAYER_MESH };

// Atoms and bonds share one molecule but draw through two mappers and
// actors, so the sphere shader replacement touches only the spheres.
struct SphereLayer {
    vtkNew<vtkMolecule> mol;
    vtkNew<MMMoleculeMapper> mapper, bond_mapper;
    vtkNew<vtkActor> actor, bond_actor;
    vtkNew<vtkFloatArray> radii;
    vtkNew<vtkUnsignedCharArray> rgb;
    std::vector<vtkIdType> bonds;  // 2 per bond
    size_t n = 0;
    bool pickable = true;
    bool has_bonds = false;
};

struct SkeletonLayer {
    vtkNew<vtkPolyData> lines, faces;
    vtkNew<vtkPolyDataMapper> line_mapper, face_mapper;
    vtkNew<vtkActor> line_actor, face_actor;
    std::vector<double> xyz;
};

struct MeshLayer {
    vtkNew<vtkPolyData> poly;
    vtkNew<vtkPolyDataMapper> mapper;
    vtkNew<vtkActor> actor;
    std::vector<double> xyz;
};

struct Layer {
    int kind = LAYER_SPHERES;
    bool visible = true;
    std::unique_ptr<SphereLayer> sph;
    std::unique_ptr<SkeletonLayer> skel;
    std::unique_ptr<MeshLayer> mesh;
};

// A sphere (or a point, r = 0) that framing and clipping must contain.
struct Ball {
    double c[3];
    double r;
};

using mm_core::guarded;
using mm_viz::grab_rgba;
using mm_viz::open_display;

bool finite3(const double *p)
{
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

} // namespace

struct mm_scene {
    mm_scene_opts opts{};
    vtkNew<vtkRenderer> ren;
    vtkNew<vtkRenderWindow> win;
    vtkNew<vtkCallbackCommand> clip_cb;
    std::vector<Layer> layers;
    bool framed = false;
    bool frozen = false;
    Display *display = nullptr;  // ours; closed after the VTK objects
    // The sliders of a running mm_scene_interact (borrowed; null otherwise).
    vtkSliderWidget *time_slider = nullptr, *lod_slider = nullptr;
    // Text: 3D labels that face the camera, and one caption in the corner.
    // The labels live on an overlay renderer (layer 1, same camera, its own
    // depth buffer), so a label inside a translucent cavity or behind atoms
    // still reads; made on the first label, so scenes without any are as before.
    vtkSmartPointer<vtkRenderer> overlay;
    std::vector<vtkSmartPointer<vtkBillboardTextActor3D>> labels;
    vtkSmartPointer<vtkTextActor> caption;
};

namespace {

void collect_balls(const mm_scene *s, std::vector<Ball> &balls)
{
    balls.clear();
    for (const Layer &l : s->layers) {
        if (!l.visible)
            continue;
        if (l.kind == LAYER_SPHERES) {
            vtkPoints *pts = l.sph->mol->GetAtomicPositionArray();
            for (size_t i = 0; i < l.sph->n; i++) {
                Ball b;
                pts->GetPoint((vtkIdType)i, b.c);
                b.r = l.sph->radii->GetValue((vtkIdType)i);
                balls.push_back(b);
            }
        } else {
            const std::vector<double> &p = l.kind == LAYER_MESH ? l.mesh->xyz : l.skel->xyz;
            for (size_t i = 0; i + 2 < p.size(); i += 3)
                balls.push_back(Ball{{p[i], p[i + 1], p[i + 2]}, 0.0});
        }
    }
}

bool balls_bounds(const std::vector<Ball> &balls, double b[6])
{
    if (balls.empty())
        return false;
    for (int k = 0; k < 3; k++) {
        b[2 * k] = HUGE_VAL;
        b[2 * k + 1] = -HUGE_VAL;
    }
    for (const Ball &ball : balls) {
        for (int k = 0; k < 3; k++) {
            b[2 * k] = std::min(b[2 * k], ball.c[k] - ball.r);
            b[2 * k + 1] = std::max(b[2 * k + 1], ball.c[k] + ball.r);
        }
    }
    return true;
}

// Before every render: near and far planes that hold every visible sphere
// whole (the mapper's own bounds are padded by only 3 Å).
void clip_to_content(vtkObject *, unsigned long, void *client, void *)
{
    mm_scene *s = static_cast<mm_scene *>(client);
    std::vector<Ball> balls;
    double b[6];
    collect_balls(s, balls);
    if (!balls_bounds(balls, b))
        return;
    double pad = 1e-3 * std::max({b[1] - b[0], b[3] - b[2], b[5] - b[4], 1.0});
    for (int k = 0; k < 3; k++) {
        b[2 * k] -= pad;
        b[2 * k + 1] += pad;
    }
    s->ren->ResetCameraClippingRange(b);
}

void setup_lights(mm_scene *s)
{
    s->ren->AutomaticLightCreationOff();
    s->ren->RemoveAllLights();
    if (s->opts.lights == MM_LIGHTS_KIT) {
        vtkNew<vtkLightKit> kit;
        kit->AddLightsToRenderer(s->ren);
    } else {
        vtkNew<vtkLight> head;
        head->SetLightTypeToHeadlight();
        s->ren->AddLight(head);
    }
}

bool valid_layer(const mm_scene *s, int layer, int kind)
{
    return s && layer >= 0 && (size_t)layer < s->layers.size() &&
           (kind < 0 || s->layers[(size_t)layer].kind == kind);
}

} // namespace

extern "C" {

void mm_scene_opts_default(mm_scene_opts *o)
{
    o->width = 640;
    o->height = 480;
    o->background = MM_BG_WHITE;
    o->parallel = 0;
    o->view_angle = 30.0;
    o->margin = 0.05;
    o->lights = MM_LIGHTS_HEADLIGHT;
    o->offscreen = 1;
    o->depth_peeling = 1;
    o->antialias = 0;
}

void mm_sphere_style_default(mm_sphere_style *st)
{
    st->rgb8 = nullptr;
    st->rgbf = nullptr;
    st->rgb[0] = st->rgb[1] = st->rgb[2] = 200;
    st->opacity = 1.0;
    st->pickable = 1;
}

void mm_skeleton_style_default(mm_skeleton_style *st)
{
    st->edge_rgb[0] = st->edge_rgb[1] = st->edge_rgb[2] = 60;
    st->edge_width = 2.0;
    st->tubes = 1;
    st->face_rgb[0] = 70;
    st->face_rgb[1] = 130;
    st->face_rgb[2] = 180;
    st->face_opacity = 0.35;
}

static int check_opts(const mm_scene_opts *o, mm_err *err)
{
    if (o->width < 1 || o->height < 1 || o->width > 16384 || o->height > 16384)
        return mm_err_set(err, MM_EINVAL, "scene: size %dx%d out of range",
                          o->width, o->height);
    if (o->background != MM_BG_WHITE && o->background != MM_BG_BLACK)
        return mm_err_set(err, MM_EINVAL, "scene: unknown background %d",
                          o->background);
    if (!(o->view_angle > 1.0 && o->view_angle < 170.0))
        return mm_err_set(err, MM_EINVAL, "scene: view angle %g out of (1, 170)",
                          o->view_angle);
    if (!(o->margin >= 0.0 && o->margin < 10.0))
        return mm_err_set(err, MM_EINVAL, "scene: margin %g out of [0, 10)",
                          o->margin);
    return MM_OK;
}

int mm_scene_create(const mm_scene_opts *opts, mm_scene **out, mm_err *err)
{
    return guarded(err, "scene", [&]() -> int {
        mm_scene_opts o;
        mm_scene_opts_default(&o);
        if (opts)
            o = *opts;
        if (!out)
            return mm_err_set(err, MM_EINVAL, "scene: no output pointer");
        int rc = check_opts(&o, err);
        if (rc != MM_OK)
            return rc;
        std::unique_ptr<mm_scene> s(new mm_scene);
        s->opts = o;
        double bg = o.background == MM_BG_BLACK ? 0.0 : 1.0;
        s->ren->SetBackground(bg, bg, bg);
        s->win->SetSize(o.width, o.height);
        s->win->SetOffScreenRendering(o.offscreen ? 1 : 0);
        s->win->SetMultiSamples(0);
        s->win->AddRenderer(s->ren);
        // FXAA instead of multisampling: the off-screen framebuffer of
        // software Mesa gains nothing from samples, and FXAA costs one pass.
        s->ren->SetUseFXAA(o.antialias ? true : false);
        if (o.depth_peeling) {
            s->win->SetAlphaBitPlanes(1);
            s->ren->SetMaximumNumberOfPeels(8);
            s->ren->SetOcclusionRatio(0.0);
        }
        vtkCamera *cam = s->ren->GetActiveCamera();
        cam->SetParallelProjection(o.parallel ? 1 : 0);
        cam->SetViewAngle(o.view_angle);
        setup_lights(s.get());
        s->clip_cb->SetCallback(clip_to_content);
        s->clip_cb->SetClientData(s.get());
        s->ren->AddObserver(vtkCommand::StartEvent, s->clip_cb);
        *out = s.release();
        return MM_OK;
    });
}

void mm_scene_free(mm_scene *s)
{
    if (!s)
        return;
    try {
        Display *d = s->display;
        s->ren->RemoveObserver(s->clip_cb);
        s->win->Finalize();
        delete s;
        if (d)
            XCloseDisplay(d);
    } catch (...) {
        // Nothing sensible to report from a destructor path.
    }
}

void mm_scene_size(const mm_scene *s, int *width, int *height)
{
    if (width)
        *width = s ? s->opts.width : 0;
    if (height)
        *height = s ? s->opts.height : 0;
}

} // extern "C"

// ---------------------------------------------------------------- spheres

namespace {

int check_spheres(size_t n, const double *xyz, const double *r,
                  const char *what, mm_err *err)
{
    if (n == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: no spheres", what);
    if (!xyz)
        return mm_err_set(err, MM_EINVAL, "%s: no centres", what);
    if (n > (size_t)1 << 31)
        return mm_err_set(err, MM_EINVAL, "%s: %zu spheres is too many", what, n);
    for (size_t i = 0; i < n; i++) {
        if (!finite3(xyz + 3 * i))
            return mm_err_set(err, MM_EINVAL,
                              "%s: sphere %zu has a non-finite centre", what, i);
        if (r && !(r[i] > 0.0 && std::isfinite(r[i])))
            return mm_err_set(err, MM_EINVAL,
                              "%s: sphere %zu has radius %g (must be > 0)",
                              what, i, r[i]);
    }
    return MM_OK;
}

void fill_colours(vtkUnsignedCharArray *rgb, size_t n, const mm_sphere_style *st)
{
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples((vtkIdType)n);
    for (size_t i = 0; i < n; i++) {
        unsigned char c[3];
        for (int k = 0; k < 3; k++) {
            if (st->rgb8) {
                c[k] = st->rgb8[3 * i + k];
            } else if (st->rgbf) {
                float f = std::min(1.0f, std::max(0.0f, st->rgbf[3 * i + k]));
                c[k] = (unsigned char)std::lround(f * 255.0f);
            } else {
                c[k] = st->rgb[k];
            }
        }
        rgb->SetTypedTuple((vtkIdType)i, c);
    }
    rgb->Modified();
}

// (Re)builds the layer's molecule from centres, keeping the radius and colour
// arrays and the bond list.  vtkMolecule cannot drop bonds, so changing bonds
// rebuilds it whole.
void build_molecule(SphereLayer &l, const double *xyz)
{
    l.mol->Initialize();
    for (size_t i = 0; i < l.n; i++)
        l.mol->AppendAtom(6, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    l.mol->GetVertexData()->AddArray(l.radii);
    l.mol->GetVertexData()->AddArray(l.rgb);
    for (size_t b = 0; b + 1 < l.bonds.size(); b += 2)
        l.mol->AppendBond(l.bonds[b], l.bonds[b + 1], 1);
    l.mol->Modified();
}

// A translucent sphere mapper draws the far half too unless back faces are
// culled, which compounds the opacity (0.5 shows as 0.75); culling keeps one
// surface, so the opacity a caller asks for is the one they see.
void set_material(vtkProperty *p, double opacity)
{
    p->SetBackfaceCulling(opacity < 1.0);
    p->SetAmbient(0.15);
    p->SetDiffuse(0.85);
    p->SetSpecular(0.25);
    p->SetSpecularPower(40.0);
    p->SetOpacity(opacity);
}

void setup_sphere_actor(SphereLayer &l, double opacity)
{
    l.mapper->SetInputData(l.mol);
    l.mapper->SetRenderAtoms(true);
    l.mapper->SetRenderBonds(false);
    l.mapper->SetAtomicRadiusTypeToCustomArrayRadius();
    l.mapper->SetAtomicRadiusArrayName(kRadii);
    l.actor->SetMapper(l.mapper);
    l.actor->GetShaderProperty()->AddGeometryShaderReplacement(
        "//VTK::Picking::Impl", true, kSphereGS, false);
    set_material(l.actor->GetProperty(), opacity);
    l.bond_mapper->SetInputData(l.mol);
    l.bond_mapper->SetRenderAtoms(false);
    l.bond_mapper->SetRenderBonds(true);
    l.bond_mapper->SetBondColorModeToSingleColor();
    l.bond_mapper->SetUseMultiCylindersForBonds(false);
    l.bond_actor->SetMapper(l.bond_mapper);
    l.bond_actor->SetVisibility(0);
    set_material(l.bond_actor->GetProperty(), opacity);
}

int add_sphere_layer(mm_scene *s, size_t n, const double *xyz, const double *r,
                     const mm_sphere_style *st, int *layer, mm_err *err)
{
    Layer l;
    l.kind = LAYER_SPHERES;
    l.sph.reset(new SphereLayer);
    SphereLayer &sl = *l.sph;
    sl.n = n;
    sl.pickable = st->pickable != 0;
    sl.radii->SetName(kRadii);
    sl.radii->SetNumberOfTuples((vtkIdType)n);
    for (size_t i = 0; i < n; i++)
        sl.radii->SetValue((vtkIdType)i, (float)r[i]);
    sl.rgb->SetName(kColours);
    fill_colours(sl.rgb, n, st);
    build_molecule(sl, xyz);
    setup_sphere_actor(sl, std::min(1.0, std::max(0.0, st->opacity)));
    s->ren->AddActor(sl.actor);
    s->ren->AddActor(sl.bond_actor);
    s->layers.push_back(std::move(l));
    if (layer)
        *layer = (int)(s->layers.size() - 1);
    (void)err;
    return MM_OK;
}

} // namespace

extern "C" {

int mm_scene_add_spheres(mm_scene *s, size_t n, const double *xyz,
                         const double *r, const mm_sphere_style *style,
                         int *layer, mm_err *err)
{
    return guarded(err, "scene: add spheres", [&]() -> int {
        mm_sphere_style st;
        mm_sphere_style_default(&st);
        if (style)
            st = *style;
        if (!s)
            return mm_err_set(err, MM_EINVAL, "scene: add spheres: no scene");
        if (!r)
            return mm_err_set(err, MM_EINVAL, "scene: add spheres: no radii");
        int rc = check_spheres(n, xyz, r, "scene: add spheres", err);
        if (rc != MM_OK)
            return rc;
        return add_sphere_layer(s, n, xyz, r, &st, layer, err);
    });
}

int mm_scene_add_voids(mm_scene *s, size_t n, const double *xyz,
                       const double *r, const unsigned char *rgb,
                       double opacity, int *layer, mm_err *err)
{
    mm_sphere_style st;
    mm_sphere_style_default(&st);
    if (rgb)
        memcpy(st.rgb, rgb, 3);
    else
        mm_palette_void(st.rgb);
    st.opacity = opacity;
    st.pickable = 0;
    return mm_scene_add_spheres(s, n, xyz, r, &st, layer, err);
}

int mm_scene_set_bonds(mm_scene *s, int layer, size_t nb, const size_t *pairs,
                       double radius, const unsigned char *rgb, mm_err *err)
{
    return guarded(err, "scene: bonds", [&]() -> int {
        if (!valid_layer(s, layer, LAYER_SPHERES))
            return mm_err_set(err, MM_EINVAL, "scene: bonds: %d is not a "
                              "sphere layer", layer);
        SphereLayer &l = *s->layers[(size_t)layer].sph;
        if (nb > 0 && (!pairs || !(radius > 0.0)))
            return mm_err_set(err, MM_EINVAL, "scene: bonds: need pairs and "
                              "a radius > 0");
        for (size_t i = 0; i < 2 * nb; i++)
            if (pairs[i] >= l.n)
                return mm_err_set(err, MM_EINVAL, "scene: bonds: bond %zu "
                                  "names sphere %zu of %zu", i / 2, pairs[i],
                                  l.n);
        std::vector<double> xyz(3 * l.n);
        vtkPoints *pts = l.mol->GetAtomicPositionArray();
        for (size_t i = 0; i < l.n; i++)
            pts->GetPoint((vtkIdType)i, &xyz[3 * i]);
        l.bonds.assign(pairs, pairs + 2 * nb);
        build_molecule(l, xyz.data());
        unsigned char grey[3] = {90, 90, 90};
        const unsigned char *c = rgb ? rgb : grey;
        l.bond_mapper->SetBondColor(c[0], c[1], c[2]);
        l.bond_mapper->SetBondRadius((float)radius);
        l.has_bonds = nb > 0;
        l.bond_actor->SetVisibility(l.has_bonds && s->layers[(size_t)layer].visible);
        return MM_OK;
    });
}

int mm_scene_update_spheres(mm_scene *s, int layer, size_t n,
                            const double *xyz, const double *r, mm_err *err)
{
    return guarded(err, "scene: update spheres", [&]() -> int {
        if (!valid_layer(s, layer, LAYER_SPHERES))
            return mm_err_set(err, MM_EINVAL, "scene: update spheres: %d is "
                              "not a sphere layer", layer);
        SphereLayer &l = *s->layers[(size_t)layer].sph;
        if (n != l.n)
            return mm_err_set(err, MM_EINVAL, "scene: update spheres: %zu "
                              "spheres given, layer %d has %zu", n, layer, l.n);
        int rc = check_spheres(n, xyz, r, "scene: update spheres", err);
        if (rc != MM_OK)
            return rc;
        vtkPoints *pts = l.mol->GetAtomicPositionArray();
        for (size_t i = 0; i < n; i++)
            pts->SetPoint((vtkIdType)i, xyz + 3 * i);
        pts->Modified();
        if (r) {
            for (size_t i = 0; i < n; i++)
                l.radii->SetValue((vtkIdType)i, (float)r[i]);
            l.radii->Modified();
        }
        l.mol->Modified();
        return MM_OK;
    });
}

int mm_scene_recolor(mm_scene *s, int layer, size_t n,
                     const unsigned char *rgb8, mm_err *err)
{
    return guarded(err, "scene: recolor", [&]() -> int {
        if (!valid_layer(s, layer, LAYER_SPHERES))
            return mm_err_set(err, MM_EINVAL, "scene: recolor: %d is not a "
                              "sphere layer", layer);
        SphereLayer &l = *s->layers[(size_t)layer].sph;
        if (n != l.n || !rgb8)
            return mm_err_set(err, MM_EINVAL, "scene: recolor: %zu colours "
                              "given, layer %d has %zu spheres", n, layer, l.n);
        mm_sphere_style st;
        mm_sphere_style_default(&st);
        st.rgb8 = rgb8;
        fill_colours(l.rgb, n, &st);
        l.mol->Modified();
        return MM_OK;
    });
}

} // extern "C"

// ---------------------------------------------------------------- skeleton

namespace {

int check_skeleton(size_t np, const double *xyz, size_t ne, const size_t *edges,
                   size_t nt, const size_t *tris, mm_err *err)
{
    if (np == 0 || !xyz)
        return mm_err_set(err, MM_EEMPTY, "scene: skeleton: no points");
    if ((ne && !edges) || (nt && !tris))
        return mm_err_set(err, MM_EINVAL, "scene: skeleton: missing index array");
    for (size_t i = 0; i < np; i++)
        if (!finite3(xyz + 3 * i))
            return mm_err_set(err, MM_EINVAL, "scene: skeleton: point %zu is "
                              "not finite", i);
    for (size_t i = 0; i < 2 * ne; i++)
        if (edges[i] >= np)
            return mm_err_set(err, MM_EINVAL, "scene: skeleton: edge %zu names "
                              "point %zu of %zu", i / 2, edges[i], np);
    for (size_t i = 0; i < 3 * nt; i++)
        if (tris[i] >= np)
            return mm_err_set(err, MM_EINVAL, "scene: skeleton: triangle %zu "
                              "names point %zu of %zu", i / 3, tris[i], np);
    return MM_OK;
}

void fill_skeleton(SkeletonLayer &l, size_t np, const double *xyz, size_t ne,
                   const size_t *edges, size_t nt, const size_t *tris)
{
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints((vtkIdType)np);
    for (size_t i = 0; i < np; i++)
        pts->SetPoint((vtkIdType)i, xyz + 3 * i);
    vtkNew<vtkCellArray> lines, polys;
    for (size_t e = 0; e < ne; e++) {
        vtkIdType ids[2] = {(vtkIdType)edges[2 * e], (vtkIdType)edges[2 * e + 1]};
        lines->InsertNextCell(2, ids);
    }
    for (size_t t = 0; t < nt; t++) {
        vtkIdType ids[3] = {(vtkIdType)tris[3 * t], (vtkIdType)tris[3 * t + 1],
                            (vtkIdType)tris[3 * t + 2]};
        polys->InsertNextCell(3, ids);
    }
    l.lines->Initialize();
    l.lines->SetPoints(pts);
    l.lines->SetLines(lines);
    l.faces->Initialize();
    l.faces->SetPoints(pts);
    l.faces->SetPolys(polys);
    l.xyz.assign(xyz, xyz + 3 * np);
}

void style_skeleton(SkeletonLayer &l, const mm_skeleton_style *st)
{
    l.line_mapper->SetInputData(l.lines);
    l.line_mapper->ScalarVisibilityOff();
    l.line_actor->SetMapper(l.line_mapper);
    vtkProperty *p = l.line_actor->GetProperty();
    p->SetColor(st->edge_rgb[0] / 255.0, st->edge_rgb[1] / 255.0,
                st->edge_rgb[2] / 255.0);
    p->SetLineWidth((float)std::max(1.0, st->edge_width));
    p->SetRenderLinesAsTubes(st->tubes ? 1 : 0);
    p->SetAmbient(0.2);
    p->SetDiffuse(0.8);
    l.face_mapper->SetInputData(l.faces);
    l.face_mapper->ScalarVisibilityOff();
    l.face_actor->SetMapper(l.face_mapper);
    vtkProperty *q = l.face_actor->GetProperty();
    q->SetColor(st->face_rgb[0] / 255.0, st->face_rgb[1] / 255.0,
                st->face_rgb[2] / 255.0);
    q->SetOpacity(std::min(1.0, std::max(0.0, st->face_opacity)));
    q->BackfaceCullingOff();
    l.face_actor->SetVisibility(st->face_opacity > 0.0);
}

} // namespace

extern "C" {

int mm_scene_add_skeleton(mm_scene *s, size_t np, const double *xyz,
                          size_t ne, const size_t *edges, size_t nt,
                          const size_t *tris, const mm_skeleton_style *style,
                          int *layer, mm_err *err)
{
    return guarded(err, "scene: skeleton", [&]() -> int {
        mm_skeleton_style st;
        mm_skeleton_style_default(&st);
        if (style)
            st = *style;
        if (!s)
            return mm_err_set(err, MM_EINVAL, "scene: skeleton: no scene");
        int rc = check_skeleton(np, xyz, ne, edges, nt, tris, err);
        if (rc != MM_OK)
            return rc;
        Layer l;
        l.kind = LAYER_SKELETON;
        l.skel.reset(new SkeletonLayer);
        fill_skeleton(*l.skel, np, xyz, ne, edges, nt, tris);
        style_skeleton(*l.skel, &st);
        s->ren->AddActor(l.skel->line_actor);
        s->ren->AddActor(l.skel->face_actor);
        s->layers.push_back(std::move(l));
        if (layer)
            *layer = (int)(s->layers.size() - 1);
        return MM_OK;
    });
}

int mm_scene_set_skeleton(mm_scene *s, int layer, size_t np, const double *xyz,
                          size_t ne, const size_t *edges, size_t nt,
                          const size_t *tris, mm_err *err)
{
    return guarded(err, "scene: skeleton", [&]() -> int {
        if (!valid_layer(s, layer, LAYER_SKELETON))
            return mm_err_set(err, MM_EINVAL, "scene: skeleton: %d is not a "
                              "skeleton layer", layer);
        int rc = check_skeleton(np, xyz, ne, edges, nt, tris, err);
        if (rc != MM_OK)
            return rc;
        fill_skeleton(*s->layers[(size_t)layer].skel, np, xyz, ne, edges, nt,
                      tris);
        return MM_OK;
    });
}

int mm_scene_show(mm_scene *s, int layer, int visible, mm_err *err)
{
    return guarded(err, "scene: show", [&]() -> int {
        if (!valid_layer(s, layer, -1))
            return mm_err_set(err, MM_EINVAL, "scene: show: no layer %d", layer);
        Layer &l = s->layers[(size_t)layer];
        l.visible = visible != 0;
        if (l.kind == LAYER_SPHERES) {
            l.sph->actor->SetVisibility(l.visible);
            l.sph->bond_actor->SetVisibility(l.visible && l.sph->has_bonds);
        } else if (l.kind == LAYER_MESH) {
            l.mesh->actor->SetVisibility(l.visible);
        } else {
            l.skel->line_actor->SetVisibility(l.visible);
            bool faces = l.skel->face_actor->GetProperty()->GetOpacity() > 0.0;
            l.skel->face_actor->SetVisibility(l.visible && faces);
        }
        return MM_OK;
    });
}

} // extern "C"

// ---------------------------------------------------------------- mesh

namespace {

int check_mesh(size_t np, const double *xyz, const unsigned char *rgb8, size_t nt,
               const size_t *tris, mm_err *err)
{
    if ((np && (!xyz || !rgb8)) || (nt && !tris))
        return mm_err_set(err, MM_EINVAL, "scene: mesh: missing array");
    for (size_t i = 0; i < np; i++)
        if (!finite3(xyz + 3 * i))
            return mm_err_set(err, MM_EINVAL, "scene: mesh: point %zu is not finite", i);
    for (size_t i = 0; i < 3 * nt; i++)
        if (tris[i] >= np)
            return mm_err_set(err, MM_EINVAL, "scene: mesh: triangle %zu names point %zu "
                              "of %zu", i / 3, tris[i], np);
    return MM_OK;
}

void fill_mesh(MeshLayer &l, size_t np, const double *xyz, const double *normals,
               const unsigned char *rgb8, size_t nt, const size_t *tris)
{
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints((vtkIdType)np);
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples((vtkIdType)np);
    vtkNew<vtkFloatArray> nrm;
    nrm->SetNumberOfComponents(3);
    nrm->SetNumberOfTuples(normals ? (vtkIdType)np : 0);
    for (size_t i = 0; i < np; i++) {
        pts->SetPoint((vtkIdType)i, xyz + 3 * i);
        for (int k = 0; k < 3; k++) {
            rgb->SetValue((vtkIdType)(3 * i + k), rgb8[3 * i + k]);
            if (normals)
                nrm->SetValue((vtkIdType)(3 * i + k), (float)normals[3 * i + k]);
        }
    }
    vtkNew<vtkCellArray> polys;
    for (size_t t = 0; t < nt; t++) {
        vtkIdType ids[3] = {(vtkIdType)tris[3 * t], (vtkIdType)tris[3 * t + 1],
                            (vtkIdType)tris[3 * t + 2]};
        polys->InsertNextCell(3, ids);
    }
    l.poly->Initialize();
    l.poly->SetPoints(pts);
    l.poly->SetPolys(polys);
    l.poly->GetPointData()->SetScalars(rgb);
    if (normals)
        l.poly->GetPointData()->SetNormals(nrm);
    l.xyz.assign(xyz, xyz + 3 * np);
}

} // namespace

extern "C" {

int mm_scene_add_mesh(mm_scene *s, size_t np, const double *xyz, const double *normals,
                      const unsigned char *rgb8, size_t nt, const size_t *tris,
                      double opacity, int *layer, mm_err *err)
{
    return guarded(err, "scene: mesh", [&]() -> int {
        if (!s)
            return mm_err_set(err, MM_EINVAL, "scene: mesh: no scene");
        if (!(opacity > 0.0 && opacity <= 1.0))
            return mm_err_set(err, MM_EINVAL, "scene: mesh: opacity %g not in (0, 1]", opacity);
        int rc = check_mesh(np, xyz, rgb8, nt, tris, err);
        if (rc != MM_OK)
            return rc;
        Layer l;
        l.kind = LAYER_MESH;
        l.mesh.reset(new MeshLayer);
        fill_mesh(*l.mesh, np, xyz, normals, rgb8, nt, tris);
        l.mesh->mapper->SetInputData(l.mesh->poly);
        l.mesh->mapper->SetColorModeToDirectScalars();
        l.mesh->mapper->ScalarVisibilityOn();
        l.mesh->actor->SetMapper(l.mesh->mapper);
        set_material(l.mesh->actor->GetProperty(), opacity);
        s->ren->AddActor(l.mesh->actor);
        s->layers.push_back(std::move(l));
        if (layer)
            *layer = (int)(s->layers.size() - 1);
        return MM_OK;
    });
}

int mm_scene_set_mesh(mm_scene *s, int layer, size_t np, const double *xyz,
                      const double *normals, const unsigned char *rgb8, size_t nt,
                      const size_t *tris, mm_err *err)
{
    return guarded(err, "scene: mesh", [&]() -> int {
        if (!valid_layer(s, layer, LAYER_MESH))
            return mm_err_set(err, MM_EINVAL, "scene: mesh: %d is not a mesh layer", layer);
        int rc = check_mesh(np, xyz, rgb8, nt, tris, err);
        if (rc != MM_OK)
            return rc;
        fill_mesh(*s->layers[(size_t)layer].mesh, np, xyz, normals, rgb8, nt, tris);
        return MM_OK;
    });
}

} // extern "C"

// ---------------------------------------------------------------- text

namespace {

void style_text(vtkTextProperty *tp, const unsigned char *rgb, int size)
{
    tp->SetFontFamilyToArial();
    tp->SetFontSize(size);
    tp->BoldOn();
    tp->SetColor(rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
}

} // namespace

extern "C" {

int mm_scene_set_labels(mm_scene *s, size_t n, const double *xyz, const char *const *text,
                        const unsigned char *rgb8, mm_err *err)
{
    return guarded(err, "scene: labels", [&]() -> int {
        if (!s || (n && (!xyz || !text || !rgb8)))
            return mm_err_set(err, MM_EINVAL, "scene: labels: missing array");
        for (size_t i = 0; i < n; i++)
            if (!finite3(xyz + 3 * i) || !text[i])
                return mm_err_set(err, MM_EINVAL, "scene: labels: label %zu is not valid", i);
        for (auto &a : s->labels)
            s->overlay->RemoveActor(a);
        s->labels.clear();
        if (n && !s->overlay) {
            s->overlay = vtkSmartPointer<vtkRenderer>::New();
            s->overlay->SetLayer(1);
            s->overlay->InteractiveOff();
            s->overlay->SetActiveCamera(s->ren->GetActiveCamera());
            s->win->SetNumberOfLayers(2);
            s->win->AddRenderer(s->overlay);
        }
        for (size_t i = 0; i < n; i++) {
            auto a = vtkSmartPointer<vtkBillboardTextActor3D>::New();
            a->SetInput(text[i]);
            a->SetPosition(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
            style_text(a->GetTextProperty(), rgb8 + 3 * i, 16);
            a->GetTextProperty()->SetJustificationToCentered();
            a->GetTextProperty()->SetVerticalJustificationToCentered();
            a->ForceOpaqueOn();
            s->overlay->AddActor(a);
            s->labels.push_back(a);
        }
        return MM_OK;
    });
}

int mm_scene_set_caption(mm_scene *s, const char *text, mm_err *err)
{
    return guarded(err, "scene: caption", [&]() -> int {
        if (!s)
            return mm_err_set(err, MM_EINVAL, "scene: caption: no scene");
        if (!text || !text[0]) {
            if (s->caption)
                s->caption->SetVisibility(0);
            return MM_OK;
        }
        if (!s->caption) {
            static const unsigned char black[3] = {20, 20, 20};
            s->caption = vtkSmartPointer<vtkTextActor>::New();
            style_text(s->caption->GetTextProperty(), black, 14);
            s->caption->GetTextProperty()->SetVerticalJustificationToTop();
            s->caption->SetDisplayPosition(6, s->opts.height - 6);
            s->ren->AddActor2D(s->caption);
        }
        s->caption->SetInput(text);
        s->caption->SetVisibility(1);
        return MM_OK;
    });
}

} // extern "C"

// ---------------------------------------------------------------- camera

namespace {

void normalize3(double v[3])
{
    double n = vtkMath::Norm(v);
    if (n > 0) {
        v[0] /= n;
        v[1] /= n;
        v[2] /= n;
    }
}

// Flips v so that its largest component is positive: eigenvectors have no
// sign of their own, and the view must not depend on the solver's whim.
void canonical_sign(double v[3])
{
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (std::fabs(v[i]) > std::fabs(v[k]) + 1e-12)
            k = i;
    if (v[k] < 0)
        for (int i = 0; i < 3; i++)
            v[i] = -v[i];
}

// Principal axes of the ball centres: axis[0] most spread, axis[2] least.
void principal_axes(const std::vector<Ball> &balls, double axis[3][3])
{
    double mean[3] = {0, 0, 0}, cov[3][3] = {{0}}, w[3], v[3][3];
    for (const Ball &b : balls)
        for (int k = 0; k < 3; k++)
            mean[k] += b.c[k] / (double)balls.size();
    for (const Ball &b : balls)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                cov[i][j] += (b.c[i] - mean[i]) * (b.c[j] - mean[j]);
    double *a[3] = {cov[0], cov[1], cov[2]}, *vv[3] = {v[0], v[1], v[2]};
    vtkMath::Jacobi(a, w, vv);  // eigenvalues in decreasing order
    for (int c = 0; c < 3; c++) {
        for (int k = 0; k < 3; k++)
            axis[c][k] = v[k][c];
        canonical_sign(axis[c]);
    }
}

// The direction from the focal point to the camera (n) and the view-up (up).
void view_axes(int view, const std::vector<Ball> &pts, double n[3], double up[3])
{
    static const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
    const double *nn = ez, *uu = ey;
    double axis[3][3];
    if (view == MM_VIEW_X) {
        nn = ex;
        uu = ez;
    } else if (view == MM_VIEW_Y) {
        nn = ey;
        uu = ez;
    } else if (view == MM_VIEW_BEST && pts.size() >= 2) {
        principal_axes(pts, axis);
        nn = axis[2];
        uu = axis[1];
    }
    for (int k = 0; k < 3; k++) {
        n[k] = nn[k];
        up[k] = uu[k];
    }
}

// Fits the balls in the view frustum: each ball must lie at least its radius
// inside every side plane, which gives the camera distance in closed form.
void fit_camera(mm_scene *s, const std::vector<Ball> &balls, const double n[3],
                const double up[3], const double focal[3])
{
    const mm_scene_opts &o = s->opts;
    double right[3], aspect = (double)o.width / (double)o.height;
    vtkMath::Cross(up, n, right);
    normalize3(right);
    double m = 1.0 + o.margin;
    double phv = vtkMath::RadiansFromDegrees(o.view_angle / 2.0);
    double phh = std::atan(aspect * std::tan(phv));
    double dist = 0.0, scale = 0.0, depth = 0.0;
    for (const Ball &b : balls) {
        double p[3] = {b.c[0] - focal[0], b.c[1] - focal[1], b.c[2] - focal[2]};
        double a = m * std::fabs(vtkMath::Dot(p, right));
        double v = m * std::fabs(vtkMath::Dot(p, up));
        double w = vtkMath::Dot(p, n), r = m * b.r;
        dist = std::max(dist, w + (r + v * std::cos(phv)) / std::sin(phv));
        dist = std::max(dist, w + (r + a * std::cos(phh)) / std::sin(phh));
        scale = std::max({scale, v + r, (a + r) / aspect});
        depth = std::max(depth, vtkMath::Norm(p) + b.r);
    }
    vtkCamera *cam = s->ren->GetActiveCamera();
    if (o.parallel)
        dist = 2.0 * depth + 1.0;
    dist = std::max(dist, 1e-6 + depth * 1e-3);
    cam->SetFocalPoint(focal[0], focal[1], focal[2]);
    cam->SetPosition(focal[0] + dist * n[0], focal[1] + dist * n[1],
                     focal[2] + dist * n[2]);
    cam->SetViewUp(up[0], up[1], up[2]);
    cam->SetParallelScale(std::max(scale, 1e-6));
    cam->OrthogonalizeViewUp();
}

// The middle of the balls' extent along the view's own axes (right, up and
// the viewing direction), which centres the picture for any view; the
// axis-aligned box centre does that only for the axis views.
void view_centre(const std::vector<Ball> &balls, const double n[3], const double up[3],
                 double c[3])
{
    double right[3], lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL},
                     hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    vtkMath::Cross(up, n, right);
    normalize3(right);
    const double *ax[3] = {right, up, n};
    for (const Ball &b : balls)
        for (int k = 0; k < 3; k++) {
            double t = vtkMath::Dot(b.c, ax[k]);
            lo[k] = std::min(lo[k], t - b.r);
            hi[k] = std::max(hi[k], t + b.r);
        }
    if (balls.empty())
        return;
    for (int i = 0; i < 3; i++)
        c[i] = 0.0;
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 3; i++)
            c[i] += ax[k][i] * (lo[k] + hi[k]) / 2.0;
}

void frame_now(mm_scene *s, int view, const double *bounds)
{
    std::vector<Ball> content, fit;
    collect_balls(s, content);
    double b[6];
    if (bounds) {
        std::copy(bounds, bounds + 6, b);
        for (int i = 0; i < 8; i++)
            fit.push_back(Ball{{b[i & 1], b[2 + ((i >> 1) & 1)],
                                b[4 + ((i >> 2) & 1)]}, 0.0});
    } else {
        if (!balls_bounds(content, b))
            return;
        fit = content;
    }
    double focal[3] = {(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2};
    double n[3], up[3];
    view_axes(view, content.empty() ? fit : content, n, up);
    view_centre(fit, n, up, focal);
    fit_camera(s, fit, n, up, focal);
    s->framed = true;
}

} // namespace

extern "C" {

int mm_scene_frame(mm_scene *s, int view, const double *bounds, mm_err *err)
{
    return guarded(err, "scene: frame", [&]() -> int {
        if (!s)
            return mm_err_set(err, MM_EINVAL, "scene: frame: no scene");
        if (view < MM_VIEW_X || view > MM_VIEW_BEST)
            return mm_err_set(err, MM_EINVAL, "scene: frame: unknown view %d",
                              view);
        if (bounds) {
            for (int k = 0; k < 3; k++)
                if (!(bounds[2 * k] <= bounds[2 * k + 1]) ||
                    !std::isfinite(bounds[2 * k]) ||
                    !std::isfinite(bounds[2 * k + 1]))
                    return mm_err_set(err, MM_EINVAL, "scene: frame: bad "
                                      "bounds on axis %d", k);
        }
        if (s->frozen)
            return MM_OK;
        frame_now(s, view, bounds);
        return MM_OK;
    });
}

void mm_scene_freeze_camera(mm_scene *s, int frozen)
{
    if (s)
        s->frozen = frozen != 0;
}

int mm_scene_get_camera(const mm_scene *s, mm_camera *cam, mm_err *err)
{
    return guarded(err, "scene: camera", [&]() -> int {
        if (!s || !cam)
            return mm_err_set(err, MM_EINVAL, "scene: camera: no scene");
        vtkCamera *c = s->ren->GetActiveCamera();
        c->GetPosition(cam->position);
        c->GetFocalPoint(cam->focal);
        c->GetViewUp(cam->up);
        cam->view_angle = c->GetViewAngle();
        cam->parallel_scale = c->GetParallelScale();
        cam->parallel = c->GetParallelProjection() ? 1 : 0;
        return MM_OK;
    });
}


// Depth peeling costs about a fifth of the frame time even with nothing
// translucent to sort, so it is on only while something translucent shows.
static bool has_translucent(const mm_scene *s)
{
    for (const Layer &l : s->layers) {
        if (!l.visible)
            continue;
        if (l.kind == LAYER_SPHERES &&
            l.sph->actor->GetProperty()->GetOpacity() < 1.0)
            return true;
        if (l.kind == LAYER_MESH && l.mesh->actor->GetProperty()->GetOpacity() < 1.0)
            return true;
        if (l.kind == LAYER_SKELETON && l.skel->face_actor->GetVisibility() &&
            l.skel->face_actor->GetProperty()->GetOpacity() < 1.0)
            return true;
    }
    return false;
}

static int prepare_render(mm_scene *s, mm_err *err)
{
    if (!s->display) {
        s->display = open_display("scene: render", err);
        if (!s->display)
            return err ? err->code : MM_EUNSUP;
        s->win->SetDisplayId(s->display);
    }
    if (!s->framed)
        frame_now(s, MM_VIEW_BEST, nullptr);
    s->ren->SetUseDepthPeeling(s->opts.depth_peeling && has_translucent(s));
    return MM_OK;
}

int mm_scene_render_rgba(mm_scene *s, unsigned char *rgba, mm_err *err)
{
    return guarded(err, "scene: render", [&]() -> int {
        if (!s || !rgba)
            return mm_err_set(err, MM_EINVAL, "scene: render: no scene or buffer");
        int rc = prepare_render(s, err);
        if (rc != MM_OK)
            return rc;
        s->win->Render();
        return grab_rgba(s->win, s->opts.width, s->opts.height, rgba,
                         "scene: render", err);
    });
}

} // extern "C"

// ---------------------------------------------------------------- picking

namespace {

// The nearest sphere of a visible, pickable layer under display pixel (x, y)
// (VTK's convention: origin at the bottom left).  Ray casting against the
// exact spheres matches what the impostors draw and needs no GL selection.
bool pick_sphere(mm_scene *s, double x, double y, int *layer, size_t *index)
{
    double p0[4], p1[4], dir[3];
    s->ren->SetDisplayPoint(x, y, 0.0);
    s->ren->DisplayToWorld();
    s->ren->GetWorldPoint(p0);
    s->ren->SetDisplayPoint(x, y, 1.0);
    s->ren->DisplayToWorld();
    s->ren->GetWorldPoint(p1);
    if (p0[3] == 0.0 || p1[3] == 0.0)
        return false;
    for (int k = 0; k < 3; k++) {
        p0[k] /= p0[3];
        dir[k] = p1[k] / p1[3] - p0[k];
    }
    normalize3(dir);
    double best = HUGE_VAL;
    for (size_t li = 0; li < s->layers.size(); li++) {
        const Layer &l = s->layers[li];
        if (l.kind != LAYER_SPHERES || !l.visible || !l.sph->pickable)
            continue;
        vtkPoints *pts = l.sph->mol->GetAtomicPositionArray();
        for (size_t i = 0; i < l.sph->n; i++) {
            double c[3], oc[3], r = l.sph->radii->GetValue((vtkIdType)i);
            pts->GetPoint((vtkIdType)i, c);
            for (int k = 0; k < 3; k++)
                oc[k] = c[k] - p0[k];
            double tca = vtkMath::Dot(oc, dir);
            double d2 = vtkMath::Dot(oc, oc) - tca * tca;
            if (d2 > r * r)
                continue;
            double t = tca - std::sqrt(r * r - d2);
            if (t < best) {
                best = t;
                *layer = (int)li;
                *index = i;
            }
        }
    }
    return best < HUGE_VAL;
}

} // namespace

extern "C" int mm_scene_pick(mm_scene *s, int x, int y, int *layer,
                             size_t *index, mm_err *err)
{
    return guarded(err, "scene: pick", [&]() -> int {
        if (!s || !layer || !index)
            return mm_err_set(err, MM_EINVAL, "scene: pick: no scene");
        if (!s->framed)
            frame_now(s, MM_VIEW_BEST, nullptr);
        int l = -1;
        size_t i = 0;
        double vy = (double)(s->opts.height - 1 - y);
        if (!pick_sphere(s, (double)x + 0.5, vy + 0.5, &l, &i))
            return mm_err_set(err, MM_EEMPTY, "scene: pick: no sphere at "
                              "(%d, %d)", x, y);
        *layer = l;
        *index = i;
        return MM_OK;
    });
}

// ---------------------------------------------------------------- for the session

namespace mm_viz {

const mm_scene_opts &scene_opts(const mm_scene *s)
{
    return s->opts;
}

vtkRenderWindow *scene_window(mm_scene *s)
{
    return s->win;
}

int scene_prepare(mm_scene *s, mm_err *err)
{
    return prepare_render(s, err);
}

void scene_rerender(mm_scene *s)
{
    s->ren->SetUseDepthPeeling(s->opts.depth_peeling && has_translucent(s));
    s->win->Render();
}

void scene_reset_view(mm_scene *s)
{
    bool frozen = s->frozen;
    s->frozen = false;
    frame_now(s, MM_VIEW_BEST, nullptr);
    s->frozen = frozen;
}

bool scene_pick_at(mm_scene *s, double x, double y, int *layer, size_t *index)
{
    return pick_sphere(s, x, y, layer, index);
}

void scene_set_sliders_widgets(mm_scene *s, vtkSliderWidget *time,
                               vtkSliderWidget *lod)
{
    s->time_slider = time;
    s->lod_slider = lod;
}

void scene_sliders_widgets(const mm_scene *s, vtkSliderWidget **time,
                           vtkSliderWidget **lod)
{
    *time = s->time_slider;
    *lod = s->lod_slider;
}

} // namespace mm_viz
