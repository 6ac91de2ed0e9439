/* Domains and the corkscrew interpolation on a synthetic two-domain chain:
 * a 90-residue poly-Ala helix whose residues 51..90 turn by a known angle
 * about a known axis through residue 50's CA, with a known shift along it
 * (the analytic answer).  The domains must recover the angle within 1°,
 * the axis within 2°, the hinge at the cut; the corkscrew's half-way frame
 * must be the half screw. */
#include "check.h"
#include "core/build.h"
#include "core/domains.h"
#include "core/interp.h"

#define NRES 90
#define CUT 50
#define ANGLE 40.0
#define SHIFT 1.5

static const double AXIS[3] = {0.48, 0.80, 0.36};   /* normalised below */

/* p turned by deg about unit u through c, plus s·u. */
static void screw_point(const double *p, const double *u, const double *c, double deg, double s,
                        double *out)
{
    double th = deg * M_PI / 180, co = cos(th), si = sin(th), v[3], cr[3];
    for (int d = 0; d < 3; d++)
        v[d] = p[d] - c[d];
    double dot = v[0] * u[0] + v[1] * u[1] + v[2] * u[2];
    cr[0] = u[1] * v[2] - u[2] * v[1];
    cr[1] = u[2] * v[0] - u[0] * v[2];
    cr[2] = u[0] * v[1] - u[1] * v[0];
    for (int d = 0; d < 3; d++)
        out[d] = c[d] + v[d] * co + cr[d] * si + u[d] * dot * (1 - co) + s * u[d];
}

typedef struct two_domains {
    mm_mol *m;
    size_t n, *group;
    double *a, *b, u[3], c[3];
} two_domains;

static void build(two_domains *t)
{
    mm_err err;
    CHECK(mm_build_polyala(NRES, -57, -47, &t->m, &err) == MM_OK);
    t->n = t->m->natoms;
    t->group = malloc(t->n * sizeof *t->group);
    t->a = malloc(3 * t->n * sizeof *t->a);
    t->b = malloc(3 * t->n * sizeof *t->b);
    double un = sqrt(AXIS[0] * AXIS[0] + AXIS[1] * AXIS[1] + AXIS[2] * AXIS[2]);
    for (int d = 0; d < 3; d++)
        t->u[d] = AXIS[d] / un;
    for (size_t i = 0; i < t->n; i++) {
        const mm_atom *at = &t->m->atoms[i];
        t->group[i] = (size_t)at->resseq;
        memcpy(t->a + 3 * i, at->xyz, 3 * sizeof *t->a);
        if (at->resseq == CUT && !strcmp(at->name, "CA"))
            memcpy(t->c, at->xyz, sizeof t->c);
    }
    for (size_t i = 0; i < t->n; i++) {
        if (t->m->atoms[i].resseq > CUT)
            screw_point(t->a + 3 * i, t->u, t->c, ANGLE, SHIFT, t->b + 3 * i);
        else
            memcpy(t->b + 3 * i, t->a + 3 * i, 3 * sizeof *t->b);
    }
}

static void release(two_domains *t)
{
    mm_mol_free(t->m);
    free(t->group);
    free(t->a);
    free(t->b);
}

/* Distance from p to the line through c along unit u. */
static double line_dist(const double *p, const double *c, const double *u)
{
    double v[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    double dot = v[0] * u[0] + v[1] * u[1] + v[2] * u[2], s = 0;
    for (int d = 0; d < 3; d++)
        s += (v[d] - dot * u[d]) * (v[d] - dot * u[d]);
    return sqrt(s);
}

static void test_two_domains(void)
{
    two_domains t;
    build(&t);
    mm_domains_result *r = NULL;
    mm_err err;
    CHECK(mm_domains_find(t.n, t.a, t.b, t.group, t.m->atoms, NULL, &r, &err) == MM_OK);
    CHECK(r && r->ndomains == 2);
    if (!r || r->ndomains != 2) {
        release(&t);
        mm_domains_free(r);
        return;
    }
    const mm_domain *mv = &r->d[1 - r->fixed];
    CHECK_MSG(fabs(mv->angle - ANGLE) < 1.0, "angle %.3f, want %.1f", mv->angle, ANGLE);
    double cosang = fabs(mv->axis[0] * t.u[0] + mv->axis[1] * t.u[1] + mv->axis[2] * t.u[2]);
    CHECK_MSG(acos(fmin(1, cosang)) * 180 / M_PI < 2.0, "axis %.3f° off",
              acos(fmin(1, cosang)) * 180 / M_PI);
    CHECK_MSG(line_dist(mv->point, t.c, t.u) < 1.0, "axis point %.3f Å off the axis",
              line_dist(mv->point, t.c, t.u));
    double sgn = mv->axis[0] * t.u[0] + mv->axis[1] * t.u[1] + mv->axis[2] * t.u[2] > 0 ? 1 : -1;
    CHECK_MSG(fabs(sgn * mv->shift - SHIFT) < 0.2, "shift %.3f, want %.1f", sgn * mv->shift, SHIFT);
    size_t nh = 0, far = 0;
    for (size_t q = 0; q < r->nres; q++)
        if (r->hinge[q]) {
            nh++;
            int resseq = t.m->atoms[r->first[q]].resseq;
            far += abs(resseq - CUT) > 3;
        }
    CHECK_MSG(nh >= 2 && far == 0, "%zu hinge residues, %zu far from the cut", nh, far);
    CHECK(mv->nres >= NRES - CUT - 3 && mv->nres <= NRES - CUT + 3);
    mm_domains_free(r);
    release(&t);
}

/* Half-way, a moving-domain atom away from the hinge sits at the half
 * screw of its A position, and the ends are exact. */
static void test_corkscrew_halfway(void)
{
    two_domains t;
    build(&t);
    mm_domains_result *r = NULL;
    mm_interp *ip = NULL;
    mm_err err;
    CHECK(mm_domains_find(t.n, t.a, t.b, t.group, t.m->atoms, NULL, &r, &err) == MM_OK);
    CHECK(mm_interp_create(MM_INTERP_CORKSCREW, t.n, t.a, t.b, r, 0.0, &ip, &err) == MM_OK);
    double *x = malloc(3 * t.n * sizeof *x), worst = 0, end = 0;
    mm_interp_frame(ip, 0.5, x);
    for (size_t i = 0; i < t.n; i++)
        if (t.m->atoms[i].resseq > CUT + 5) {
            double want[3];
            screw_point(t.a + 3 * i, t.u, t.c, ANGLE / 2, SHIFT / 2, want);
            for (int d = 0; d < 3; d++)
                worst = fmax(worst, fabs(x[3 * i + d] - want[d]));
        }
    CHECK_MSG(worst < 0.01, "half-way frame %.4f Å off the half screw", worst);
    mm_interp_frame(ip, 1.0, x);
    for (size_t k = 0; k < 3 * t.n; k++)
        end = fmax(end, fabs(x[k] - t.b[k]));
    CHECK_MSG(end < 1e-6, "t = 1 is %.2g Å off B", end);
    CHECK(mm_interp_create(MM_INTERP_CORKSCREW, t.n, t.a, t.b, NULL, 0.0, &ip, &err) == MM_EINVAL);
    mm_interp_free(ip);
    mm_domains_free(r);
    free(x);
    release(&t);
}

static void test_rates(void)
{
    CHECK_NEAR(mm_interp_rate_apply(MM_RATE_LINEAR, 0.3), 0.3, 1e-12);
    CHECK_NEAR(mm_interp_rate_apply(MM_RATE_SINUSOIDAL, 0.25), (1 - cos(M_PI / 4)) / 2, 1e-12);
    CHECK_NEAR(mm_interp_rate_apply(MM_RATE_RAMP, 0.5), 1 - cos(M_PI / 4), 1e-12);
    CHECK_NEAR(mm_interp_rate_apply(MM_RATE_RAMP, 1.0), 1.0, 0);
    CHECK(mm_interp_method_parse("corkscrew") == MM_INTERP_CORKSCREW);
    CHECK(mm_interp_method_parse("spiral") < 0);
    CHECK(mm_interp_rate_parse("sinusoidal") == MM_RATE_SINUSOIDAL);
}

int main(void)
{
    RUN(test_two_domains);
    RUN(test_corkscrew_halfway);
    RUN(test_rates);
    return check_report();
}
