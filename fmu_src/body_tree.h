/* The seated body as data: the mass m0 on the cushion, up to
 * TREE_MAX_BODIES masses each hanging from a parent (m0 or an earlier mass)
 * on a spring and a damper, and an optional contact element in series with
 * the cushion through a massless interface point. Every driver code runs
 * through this: rigid = no body, one_dof = m1 on m0, two_dof = m1 and m2 on
 * m0, body_tree = the body_* parameters. */
#ifndef SEAT_BODY_TREE_H
#define SEAT_BODY_TREE_H

#include <stddef.h>

#include "parameters.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

#define TREE_MAX_BODIES 5

/* State vector layout (relative coordinates, positive up):
 *   0, 1   suspension travel x1 = z1 - z0 and its rate
 *   2, 3   x2 = z(m0) - z1 and its rate
 *   4 + 2(i-1), 5 + 2(i-1)   body i relative to its parent, and its rate
 *   4 + 2n  with a contact element: the interface point zp - z1 (the cushion
 *           deflection), a first-order state (the point has no mass). */
enum { S_X1 = 0, S_V1, S_X2, S_V2, S_BODY };
#define TREE_MAX_STATES (S_BODY + 2 * TREE_MAX_BODIES + 1)

typedef struct {
    int n;       /* body masses above m0 */
    int contact; /* 1: contact element between the cushion and m0 */
    int parent[TREE_MAX_BODIES + 1];                                        /* of body i; 0 = m0 */
    double mass[TREE_MAX_BODIES + 1], k[TREE_MAX_BODIES + 1], c[TREE_MAX_BODIES + 1]; /* [0]: m0 */
    double k_cushion, c_cushion, k_contact, c_contact; /* cushion and contact element */
} BodyTree;

/* The body side of the equations at one state, given the cushion. */
typedef struct {
    double Fc;      /* cushion force: +Fc on ms, -Fc on m0 (through the contact element if any) */
    double xp_rate; /* rate of the interface point relative to z1 (contact only) */
    double a[TREE_MAX_BODIES + 1]; /* absolute accelerations: [0] m0, [i] body i */
} TreeEval;

/* The tree of the chosen driver code; call once the parameters are final. */
void body_tree_build(const ModelParams *p, BodyTree *t);
/* Consistency rules the XML cannot state; message names the parameter. */
int body_tree_check(const ModelParams *p, char *msg, size_t len);
int body_tree_state_count(const BodyTree *t);
int body_tree_contact_state(const BodyTree *t); /* index of the interface-point state */

/* The cushion force (and the interface point's rate): state only. */
double body_tree_cushion_force(const BodyTree *t, const double *y, double *xp_rate);
/* Cushion force and body accelerations: they depend on the state only. */
void body_tree_evaluate(const BodyTree *t, const double *y, TreeEval *e);
/* dy of the states from index S_X2 on, with a1 the suspension acceleration. */
void body_tree_derivatives(const BodyTree *t, const double *y, const TreeEval *e, double a1, double *dy);
/* The driver-seat interface: m0 without a contact element, the interface
 * point with one (which follows the suspension through Cc). */
double body_tree_seat_acceleration(const BodyTree *t, const double *y, const TreeEval *e, double a1);
/* The interface point's velocity relative to the seat frame (z1). */
double body_tree_seat_relative_velocity(const BodyTree *t, const double *y, const TreeEval *e);
double body_tree_cushion_deflection(const BodyTree *t, const double *y);
double body_tree_contact_deflection(const BodyTree *t, const double *y);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
