/* The seated body as a tree of masses; see body_tree.h and MODEL.md. */
#include "body_tree.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void add_body(BodyTree *t, int parent, double mass, double k, double c)
{
    const int i = ++t->n;
    t->parent[i] = parent;
    t->mass[i] = mass;
    t->k[i] = k;
    t->c[i] = c;
}

/* The body_* parameters as arrays, index 0 = body 1. */
typedef struct {
    double mass[TREE_MAX_BODIES], k[TREE_MAX_BODIES], c[TREE_MAX_BODIES];
    int parent[TREE_MAX_BODIES];
} BodySlots;

static BodySlots body_slots(const ModelParams *p)
{
    const BodySlots s = {
        {p->body_mass_1, p->body_mass_2, p->body_mass_3, p->body_mass_4, p->body_mass_5},
        {p->body_k_1, p->body_k_2, p->body_k_3, p->body_k_4, p->body_k_5},
        {p->body_c_1, p->body_c_2, p->body_c_3, p->body_c_4, p->body_c_5},
        {p->body_parent_1, p->body_parent_2, p->body_parent_3, p->body_parent_4, p->body_parent_5},
    };
    return s;
}

void body_tree_build(const ModelParams *p, BodyTree *t)
{
    memset(t, 0, sizeof *t);
    t->mass[0] = p->m0;
    t->k_cushion = p->Kc;
    t->c_cushion = p->Cc;
    switch (p->driver) {
    case DRIVER_ONE_DOF:
        add_body(t, 0, p->m1, p->K1, p->C1);
        break;
    case DRIVER_TWO_DOF:
        add_body(t, 0, p->m1, p->K1, p->C1);
        add_body(t, 0, p->m2, p->K2, p->C2);
        break;
    case DRIVER_BODY_TREE: {
        /* Built from unchecked parameters too (outputs during initialisation):
         * never index out of range; body_tree_check refuses such values. */
        const BodySlots s = body_slots(p);
        const int n = p->body_count < 0 ? 0 : (p->body_count > TREE_MAX_BODIES ? TREE_MAX_BODIES : p->body_count);
        for (int i = 0; i < n; i++)
            add_body(t, s.parent[i] >= 0 && s.parent[i] <= i ? s.parent[i] : 0, s.mass[i], s.k[i], s.c[i]);
        t->contact = p->contact_k > 0.0;
        t->k_contact = p->contact_k;
        t->c_contact = p->contact_c;
        break;
    }
    default: /* rigid: m0 alone */
        break;
    }
}

int body_tree_check(const ModelParams *p, char *msg, size_t len)
{
    if (p->driver != DRIVER_BODY_TREE) return 0;
    if (p->body_count < 0 || p->body_count > TREE_MAX_BODIES) {
        snprintf(msg, len, "parameter body_count = %d must be in 0..%d", p->body_count, TREE_MAX_BODIES);
        return 1;
    }
    const BodySlots s = body_slots(p);
    for (int i = 0; i < p->body_count; i++) {
        const int b = i + 1;
        if (!(isfinite(s.mass[i]) && s.mass[i] > 0.0)) {
            snprintf(msg, len, "parameter body_mass_%d = %g kg must be positive and finite (body_count = %d)", b,
                     s.mass[i], p->body_count);
            return 1;
        }
        if (!(isfinite(s.k[i]) && s.k[i] > 0.0)) {
            snprintf(msg, len, "parameter body_k_%d = %g N/m must be positive and finite (body_count = %d)", b,
                     s.k[i], p->body_count);
            return 1;
        }
        if (!(isfinite(s.c[i]) && s.c[i] >= 0.0)) {
            snprintf(msg, len, "parameter body_c_%d = %g N.s/m must be non-negative and finite", b, s.c[i]);
            return 1;
        }
        if (s.parent[i] < 0 || s.parent[i] > i) {
            snprintf(msg, len, "parameter body_parent_%d = %d must be 0 (m0) or an earlier body mass 1..%d", b,
                     s.parent[i], i);
            return 1;
        }
    }
    if (!(isfinite(p->contact_k) && p->contact_k >= 0.0)) {
        snprintf(msg, len, "parameter contact_k = %g N/m must be non-negative and finite", p->contact_k);
        return 1;
    }
    if (!(isfinite(p->contact_c) && p->contact_c >= 0.0)) {
        snprintf(msg, len, "parameter contact_c = %g N.s/m must be non-negative and finite", p->contact_c);
        return 1;
    }
    /* The interface point has no mass: its rate comes from the damping on
     * either side. Without any, cushion and contact would be two springs in
     * series, an algebraic constraint this first-order state cannot carry. */
    if (p->contact_k > 0.0 && !(p->Cc + p->contact_c > 0.0)) {
        snprintf(msg, len,
                 "parameter contact_k = %g N/m with Cc = 0 and contact_c = 0: the massless interface point needs "
                 "damping on one side (set Cc or contact_c > 0)",
                 p->contact_k);
        return 1;
    }
    return 0;
}

int body_tree_state_count(const BodyTree *t)
{
    return S_BODY + 2 * t->n + t->contact;
}

int body_tree_contact_state(const BodyTree *t)
{
    return S_BODY + 2 * t->n;
}

double body_tree_cushion_force(const BodyTree *t, const double *y, double *xp_rate)
{
    const double x2 = y[S_X2], v2 = y[S_V2];
    if (!t->contact) {
        *xp_rate = 0.0;
        return t->k_cushion * x2 + t->c_cushion * v2;
    }
    /* Force balance of the massless point: Kc xp + Cc xp' = contact_k (x2 - xp) + contact_c (x2' - xp'). */
    const double xp = y[body_tree_contact_state(t)], damping = t->c_cushion + t->c_contact;
    *xp_rate = damping > 0.0 ? (t->k_contact * (x2 - xp) + t->c_contact * v2 - t->k_cushion * xp) / damping : 0.0;
    return t->k_cushion * xp + t->c_cushion * *xp_rate;
}

void body_tree_evaluate(const BodyTree *t, const double *y, TreeEval *e)
{
    double Fb[TREE_MAX_BODIES + 1];
    e->Fc = body_tree_cushion_force(t, y, &e->xp_rate);
    /* Each spring-damper pulls its body towards its parent and the parent
     * back: m_i a_i = -Fb_i + sum of the Fb of its children. Summed in body
     * order, which keeps the thesis drivers' operation order. */
    e->a[0] = -e->Fc;
    for (int i = 1; i <= t->n; i++) {
        const int xi = S_BODY + 2 * (i - 1);
        Fb[i] = t->k[i] * y[xi] + t->c[i] * y[xi + 1];
        e->a[i] = -Fb[i];
    }
    for (int i = 1; i <= t->n; i++) e->a[t->parent[i]] += Fb[i];
    for (int i = 0; i <= t->n; i++) e->a[i] /= t->mass[i];
}

void body_tree_derivatives(const BodyTree *t, const double *y, const TreeEval *e, double a1, double *dy)
{
    dy[S_X2] = y[S_V2];
    dy[S_V2] = e->a[0] - a1;
    for (int i = 1; i <= t->n; i++) {
        const int xi = S_BODY + 2 * (i - 1);
        dy[xi] = y[xi + 1];
        dy[xi + 1] = e->a[i] - e->a[t->parent[i]];
    }
    if (t->contact) dy[body_tree_contact_state(t)] = e->xp_rate;
}

double body_tree_seat_acceleration(const BodyTree *t, const double *y, const TreeEval *e, double a1)
{
    if (!t->contact) return e->a[0];
    /* zp'' = z1'' + xp'', xp'' from the time derivative of the force balance. */
    const double damping = t->c_cushion + t->c_contact;
    if (!(damping > 0.0)) return a1;
    return a1 + (t->k_contact * (y[S_V2] - e->xp_rate) + t->c_contact * (e->a[0] - a1) - t->k_cushion * e->xp_rate) /
                    damping;
}

double body_tree_seat_relative_velocity(const BodyTree *t, const double *y, const TreeEval *e)
{
    return t->contact ? e->xp_rate : y[S_V2];
}

double body_tree_cushion_deflection(const BodyTree *t, const double *y)
{
    return t->contact ? y[body_tree_contact_state(t)] : y[S_X2];
}

double body_tree_contact_deflection(const BodyTree *t, const double *y)
{
    return t->contact ? y[S_X2] - y[body_tree_contact_state(t)] : 0.0;
}
