/* core/kdtree.c — implicit balanced k-d tree.
 *
 * The points are permuted so that every range [lo, hi) larger than a leaf
 * has its median (along the axis of largest spread, ties by index) at
 * mid = lo + (hi - lo) / 2, the smaller half before it and the larger after.
 * The tree therefore needs no node records: only the split axis of each
 * median, and queries recompute the same ranges.  Ordering by
 * (coordinate, index) makes every key distinct, so the layout, and with it
 * the visiting order, is fully determined by the input.
 */
#include "core/kdtree.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

enum { LEAF = 8 };

typedef struct kd_pt {
    double x[3];
    size_t id;
} kd_pt;

struct mm_kdtree {
    size_t n;
    kd_pt *pt;
    unsigned char *axis;  /* split axis of the median of each range */
    size_t *minid;        /* at each median: the smallest id of its range */
};

static int pt_less(const kd_pt *a, const kd_pt *b, int ax)
{
    return a->x[ax] < b->x[ax] || (a->x[ax] == b->x[ax] && a->id < b->id);
}

static void pt_swap(kd_pt *a, kd_pt *b)
{
    kd_pt t = *a;
    *a = *b;
    *b = t;
}

/* Moves the k-th smallest of pt[lo, hi) (by axis ax) to position k, the
 * smaller ones before it and the larger after (Hoare quickselect). */
static void select_kth(kd_pt *pt, size_t lo, size_t hi, size_t k, int ax)
{
    while (hi - lo > 2) {
        size_t m = lo + (hi - lo) / 2, last = hi - 1;
        if (pt_less(&pt[m], &pt[lo], ax)) pt_swap(&pt[m], &pt[lo]);
        if (pt_less(&pt[last], &pt[lo], ax)) pt_swap(&pt[last], &pt[lo]);
        if (pt_less(&pt[last], &pt[m], ax)) pt_swap(&pt[last], &pt[m]);
        kd_pt pv = pt[m];
        size_t i = lo, j = last;
        for (;;) {
            while (pt_less(&pt[i], &pv, ax)) i++;
            while (pt_less(&pv, &pt[j], ax)) j--;
            if (i >= j)
                break;
            pt_swap(&pt[i], &pt[j]);
            i++;
            j--;
        }
        /* Now pt[lo..j] <= pv <= pt[j+1..hi). */
        if (k <= j)
            hi = j + 1;
        else
            lo = j + 1;
    }
    if (hi - lo == 2 && pt_less(&pt[lo + 1], &pt[lo], ax))
        pt_swap(&pt[lo], &pt[lo + 1]);
}

static int widest_axis(const kd_pt *pt, size_t lo, size_t hi)
{
    double mn[3], mx[3];
    for (int a = 0; a < 3; a++)
        mn[a] = mx[a] = pt[lo].x[a];
    for (size_t i = lo + 1; i < hi; i++)
        for (int a = 0; a < 3; a++) {
            if (pt[i].x[a] < mn[a]) mn[a] = pt[i].x[a];
            if (pt[i].x[a] > mx[a]) mx[a] = pt[i].x[a];
        }
    int best = 0;
    for (int a = 1; a < 3; a++)
        if (mx[a] - mn[a] > mx[best] - mn[best])
            best = a;
    return best;
}

static void build(mm_kdtree *t, size_t lo, size_t hi)
{
    while (hi - lo > LEAF) {
        size_t mid = lo + (hi - lo) / 2;
        int ax = widest_axis(t->pt, lo, hi);
        select_kth(t->pt, lo, hi, mid, ax);
        t->axis[mid] = (unsigned char)ax;
        build(t, lo, mid);
        lo = mid + 1;
    }
}

/* Fills minid for the range [lo, hi) and returns its smallest id. */
static size_t build_minid(mm_kdtree *t, size_t lo, size_t hi)
{
    size_t m = (size_t)-1;
    if (hi - lo <= LEAF) {
        for (size_t i = lo; i < hi; i++)
            if (t->pt[i].id < m)
                m = t->pt[i].id;
        return m;
    }
    size_t mid = lo + (hi - lo) / 2, a = build_minid(t, lo, mid), b = build_minid(t, mid + 1, hi);
    m = t->pt[mid].id;
    if (a < m)
        m = a;
    if (b < m)
        m = b;
    t->minid[mid] = m;
    return m;
}

static size_t range_minid(const mm_kdtree *t, size_t lo, size_t hi)
{
    if (hi - lo > LEAF)
        return t->minid[lo + (hi - lo) / 2];
    size_t m = (size_t)-1;
    for (size_t i = lo; i < hi; i++)
        if (t->pt[i].id < m)
            m = t->pt[i].id;
    return m;
}

int mm_kdtree_create(size_t n, const double *xyz, mm_kdtree **out,
                     mm_err *err)
{
    if (!out || (n && !xyz))
        return mm_err_set(err, MM_EINVAL, "kdtree: NULL argument");
    for (size_t i = 0; i < 3 * n; i++)
        if (!isfinite(xyz[i]))
            return mm_err_set(err, MM_EINVAL,
                              "kdtree: point %zu has a non-finite coordinate",
                              i / 3);
    mm_kdtree *t = calloc(1, sizeof *t);
    if (!t)
        goto fail;
    t->n = n;
    t->pt = mm_alloc_array(n, sizeof *t->pt);
    t->axis = mm_calloc_array(n, 1);
    t->minid = mm_alloc_array(n, sizeof *t->minid);
    if (!t->pt || !t->axis || !t->minid)
        goto fail;
    for (size_t i = 0; i < n; i++) {
        memcpy(t->pt[i].x, xyz + 3 * i, sizeof t->pt[i].x);
        t->pt[i].id = i;
    }
    if (n) {
        build(t, 0, n);
        build_minid(t, 0, n);
    }
    *out = t;
    return MM_OK;
fail:
    mm_kdtree_free(t);
    return mm_err_set(err, MM_ENOMEM, "kdtree: out of memory (%zu points)", n);
}

void mm_kdtree_free(mm_kdtree *tree)
{
    if (!tree)
        return;
    free(tree->pt);
    free(tree->axis);
    free(tree->minid);
    free(tree);
}

size_t mm_kdtree_size(const mm_kdtree *tree)
{
    return tree ? tree->n : 0;
}

static double dist2(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

/* (d, id) strictly before (e, jd). */
static int hit_less(double d, size_t id, double e, size_t jd)
{
    return d < e || (d == e && id < jd);
}

/* A bounded max-heap on (d2, id): the k best seen so far, worst on top. */
typedef struct kd_heap {
    size_t k, n;
    size_t *idx;
    double *d2;
} kd_heap;

static void heap_sift_down(kd_heap *h, size_t i)
{
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, m = i;
        if (l < h->n && hit_less(h->d2[m], h->idx[m], h->d2[l], h->idx[l]))
            m = l;
        if (r < h->n && hit_less(h->d2[m], h->idx[m], h->d2[r], h->idx[r]))
            m = r;
        if (m == i)
            return;
        double td = h->d2[i]; h->d2[i] = h->d2[m]; h->d2[m] = td;
        size_t ti = h->idx[i]; h->idx[i] = h->idx[m]; h->idx[m] = ti;
        i = m;
    }
}

static void heap_offer(kd_heap *h, double d, size_t id)
{
    if (h->n < h->k) {
        size_t i = h->n++;
        while (i > 0) {
            size_t p = (i - 1) / 2;
            if (!hit_less(h->d2[p], h->idx[p], d, id))
                break;
            h->d2[i] = h->d2[p];
            h->idx[i] = h->idx[p];
            i = p;
        }
        h->d2[i] = d;
        h->idx[i] = id;
    } else if (hit_less(d, id, h->d2[0], h->idx[0])) {
        h->d2[0] = d;
        h->idx[0] = id;
        heap_sift_down(h, 0);
    }
}

/* The current pruning bound: a subtree whose splitting plane lies farther
 * than this (squared) cannot hold a better point. */
static double heap_bound(const kd_heap *h)
{
    return h->n < h->k ? INFINITY : h->d2[0];
}

static void knn_rec(const mm_kdtree *t, size_t lo, size_t hi,
                    const double *q, kd_heap *h)
{
    while (hi - lo > LEAF) {
        size_t mid = lo + (hi - lo) / 2;
        int ax = t->axis[mid];
        double diff = q[ax] - t->pt[mid].x[ax];
        heap_offer(h, dist2(q, t->pt[mid].x), t->pt[mid].id);
        /* On the plane itself the lower side first: it holds the smaller
         * indices of the points that share the plane's coordinate. */
        size_t nlo = diff <= 0 ? lo : mid + 1, nhi = diff <= 0 ? mid : hi;
        size_t flo = diff <= 0 ? mid + 1 : lo, fhi = diff <= 0 ? hi : mid;
        knn_rec(t, nlo, nhi, q, h);
        /* Equal distance must still be visited when a tie may have a
         * smaller index on the far side; when all its indices are larger
         * than the worst kept one it cannot (without this, n coincident
         * points made every query visit all n). */
        double bound = heap_bound(h);
        if (diff * diff > bound
            || (diff * diff == bound && range_minid(t, flo, fhi) > h->idx[0]))
            return;
        lo = flo;
        hi = fhi;
    }
    for (size_t i = lo; i < hi; i++)
        heap_offer(h, dist2(q, t->pt[i].x), t->pt[i].id);
}

/* Sorts hits by (d2, id) through an array of pairs. */
typedef struct kd_hit {
    double d2;
    size_t id;
} kd_hit;

static int hit_cmp(const void *a, const void *b)
{
    const kd_hit *x = a, *y = b;
    if (hit_less(x->d2, x->id, y->d2, y->id))
        return -1;
    return hit_less(y->d2, y->id, x->d2, x->id) ? 1 : 0;
}

static void sort_hits(size_t n, size_t *idx, double *d2, kd_hit *tmp)
{
    for (size_t i = 0; i < n; i++) {
        tmp[i].d2 = d2[i];
        tmp[i].id = idx[i];
    }
    qsort(tmp, n, sizeof *tmp, hit_cmp);
    for (size_t i = 0; i < n; i++) {
        d2[i] = tmp[i].d2;
        idx[i] = tmp[i].id;
    }
}

long mm_kdtree_nearest(const mm_kdtree *tree, const double q[3], double *d2)
{
    size_t idx;
    double d;
    if (mm_kdtree_knn(tree, q, 1, &idx, &d) == 0)
        return -1;
    if (d2)
        *d2 = d;
    return (long)idx;
}

/* Sorts the heap contents in place (heapsort: pop the worst to the end). */
static void heap_sort(kd_heap *h)
{
    size_t n = h->n;
    while (h->n > 1) {
        size_t last = h->n - 1;
        double td = h->d2[0]; h->d2[0] = h->d2[last]; h->d2[last] = td;
        size_t ti = h->idx[0]; h->idx[0] = h->idx[last]; h->idx[last] = ti;
        h->n--;
        heap_sift_down(h, 0);
    }
    h->n = n;
}

size_t mm_kdtree_knn(const mm_kdtree *tree, const double q[3], size_t k,
                     size_t *idx, double *d2)
{
    if (!tree || tree->n == 0 || k == 0 || !idx || !d2)
        return 0;
    kd_heap h = {.k = k < tree->n ? k : tree->n, .n = 0, .idx = idx, .d2 = d2};
    knn_rec(tree, 0, tree->n, q, &h);
    heap_sort(&h);
    return h.n;
}

static int hits_push(mm_kdtree_hits *h, size_t id, double d)
{
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 32;
        size_t *ni = mm_realloc_array(h->idx, cap, sizeof *ni);
        if (!ni)
            return MM_ENOMEM;
        h->idx = ni;
        double *nd = mm_realloc_array(h->d2, cap, sizeof *nd);
        if (!nd)
            return MM_ENOMEM;
        h->d2 = nd;
        h->cap = cap;
    }
    h->idx[h->n] = id;
    h->d2[h->n] = d;
    h->n++;
    return MM_OK;
}

static int radius_rec(const mm_kdtree *t, size_t lo, size_t hi,
                      const double *q, double r2, mm_kdtree_hits *h)
{
    while (hi - lo > LEAF) {
        size_t mid = lo + (hi - lo) / 2;
        int ax = t->axis[mid];
        double diff = q[ax] - t->pt[mid].x[ax];
        double d = dist2(q, t->pt[mid].x);
        if (d <= r2 && hits_push(h, t->pt[mid].id, d) != MM_OK)
            return MM_ENOMEM;
        size_t nlo = diff < 0 ? lo : mid + 1, nhi = diff < 0 ? mid : hi;
        size_t flo = diff < 0 ? mid + 1 : lo, fhi = diff < 0 ? hi : mid;
        if (radius_rec(t, nlo, nhi, q, r2, h) != MM_OK)
            return MM_ENOMEM;
        if (diff * diff > r2)
            return MM_OK;
        lo = flo;
        hi = fhi;
    }
    for (size_t i = lo; i < hi; i++) {
        double d = dist2(q, t->pt[i].x);
        if (d <= r2 && hits_push(h, t->pt[i].id, d) != MM_OK)
            return MM_ENOMEM;
    }
    return MM_OK;
}

int mm_kdtree_radius(const mm_kdtree *tree, const double q[3], double r,
                     mm_kdtree_hits *hits, mm_err *err)
{
    if (!tree || !hits)
        return mm_err_set(err, MM_EINVAL, "kdtree: NULL argument");
    hits->n = 0;
    if (tree->n == 0 || !(r >= 0))
        return MM_OK;
    if (radius_rec(tree, 0, tree->n, q, r * r, hits) != MM_OK)
        return mm_err_set(err, MM_ENOMEM, "kdtree: out of memory");
    if (hits->n > 1) {
        kd_hit *tmp = mm_alloc_array(hits->n, sizeof *tmp);
        if (!tmp)
            return mm_err_set(err, MM_ENOMEM, "kdtree: out of memory");
        sort_hits(hits->n, hits->idx, hits->d2, tmp);
        free(tmp);
    }
    return MM_OK;
}

void mm_kdtree_hits_free(mm_kdtree_hits *hits)
{
    if (!hits)
        return;
    free(hits->idx);
    free(hits->d2);
    memset(hits, 0, sizeof *hits);
}
