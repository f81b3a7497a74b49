/* Physics of the seat-suspension-driver model; see model.h and MODEL.md. */
#include "model.h"

#include <math.h>

#include "portable_math.h"
#include <stdio.h>

void model_prepare(Model *m)
{
    double cos_theta;
    pm_sincos_quadrant(m->p.theta, &m->sin_theta, &cos_theta);
    m->tan_theta = m->sin_theta / cos_theta;
    body_tree_build(&m->p, &m->tree);
    m->n_tree = body_tree_state_count(&m->tree);
    const double hd = m->p.MH / m->tan_theta;
    m->damper_length = sqrt(hd * hd + m->p.MH * m->p.MH);
    m->actuator_rate = 6.283185307179586 * m->p.actuator_bandwidth;
}

int model_state_count(const Model *m)
{
    switch (m->p.damper_model) {
    case DAMPER_MODEL_MR: return m->n_tree + MR_STATES;
    case DAMPER_MODEL_ACTIVE: return m->n_tree + ACT_STATES;
    default: return m->n_tree;
    }
}

static int check_positive(const char *name, double v, const char *unit, char *msg, size_t len)
{
    if (isfinite(v) && v > 0.0) return 0;
    snprintf(msg, len, "parameter %s = %g %s must be positive and finite", name, v, unit);
    return 1;
}

int model_check_params(const ModelParams *p, char *msg, size_t len)
{
    /* The model description states min = 0 for these; 0 is not a model.
     * Every mass and stiffness must be positive, also those the chosen driver
     * model does not use: a rule with no exceptions is easier to trust. */
    if (check_positive("m0", p->m0, "kg", msg, len) || check_positive("ms", p->ms, "kg", msg, len) ||
        check_positive("m1", p->m1, "kg", msg, len) || check_positive("m2", p->m2, "kg", msg, len) ||
        check_positive("K1", p->K1, "N/m", msg, len) || check_positive("K2", p->K2, "N/m", msg, len) ||
        check_positive("Kc", p->Kc, "N/m", msg, len) || check_positive("K1A", p->K1A, "N/m", msg, len) ||
        check_positive("K1B_ext", p->K1B_ext, "N/m", msg, len) ||
        check_positive("K1B_comp", p->K1B_comp, "N/m", msg, len) ||
        check_positive("beta", p->beta, "m", msg, len) || check_positive("theta", p->theta, "rad", msg, len) ||
        check_positive("MH", p->MH, "m", msg, len) || check_positive("atol", p->atol, "", msg, len))
        return 1;
    if (!(p->rtol > 0.0 && p->rtol < 1.0)) {
        snprintf(msg, len, "parameter rtol = %g must be in (0, 1)", p->rtol);
        return 1;
    }
    if (p->damper_mount == DAMPER_MOUNT_VARIABLE_ANGLE) {
        if (!(p->theta < PM_PIO2_HI)) {
            snprintf(msg, len, "parameter theta = %g rad must be in (0, pi/2) with the variable_angle mount", p->theta);
            return 1;
        }
        /* Beyond MH the damper would pass through horizontal inside the free travel. */
        if (!(p->MH > p->beta)) {
            snprintf(msg, len, "parameter MH = %g m must exceed beta = %g m with the variable_angle mount", p->MH,
                     p->beta);
            return 1;
        }
    }
    if (p->damper_model == DAMPER_MODEL_ACTIVE &&
        check_positive("actuator_stop_depth", p->actuator_stop_depth, "m", msg, len))
        return 1;
    if (p->damper_model == DAMPER_MODEL_MR) {
        if (check_positive("mr_force_scale", p->mr_force_scale, "", msg, len) ||
            check_positive("mr_eta", p->mr_eta, "1/s", msg, len))
            return 1;
        /* c0 + c1 divides the rate of the internal displacement y */
        if (!(p->mr_c0a + p->mr_c1a > 0.0)) {
            snprintf(msg, len, "parameters mr_c0a = %g and mr_c1a = %g N.s/m: their sum must be positive", p->mr_c0a,
                     p->mr_c1a);
            return 1;
        }
    }
    return body_tree_check(p, msg, len);
}

int model_warning(const ModelParams *p, char *msg, size_t len)
{
    const ModelParams start = MODEL_PARAMS_DEFAULTS;
    BodyTree t;
    body_tree_build(p, &t);
    if (t.n > 0 && p->m0 == start.m0) {
        /* The start values are the rigid laboratory load: a body model on it
         * is an 85 kg driver, almost certainly not what was meant. */
        snprintf(msg, len,
                 "driver = %d with m0 = %g kg, the rigid load: set m0 and the body model's masses, stiffnesses "
                 "and damping too (m1, K1, C1, m2, K2, C2 or body_*; seatfmu.presets)",
                 p->driver, p->m0);
        return 1;
    }
    return 0;
}

double model_input(const ModelContext *c, double t)
{
    return c->u + c->du * (t - c->t_u);
}

double model_floor_velocity(const ModelContext *c, double v0, double t)
{
    const double dt = t - c->t_u;
    return v0 + dt * (c->u + 0.5 * c->du * dt);
}

int model_command(const ModelParams *p, double damper_command, double actuator_force, ModelCommand *cmd)
{
    const double fmax = p->actuator_force_max;
    cmd->damper = damper_command < 0.0 ? 0.0 : (damper_command > 1.0 ? 1.0 : damper_command);
    cmd->force = actuator_force < -fmax ? -fmax : (actuator_force > fmax ? fmax : actuator_force);
    switch (p->damper_model) {
    case DAMPER_MODEL_MR: return cmd->damper != damper_command;
    case DAMPER_MODEL_ACTIVE: return cmd->force != actuator_force;
    default: return 0; /* the passive damper takes no command */
    }
}

void model_initial_state(const Model *m, const ModelCommand *cmd, double *y)
{
    if (m->p.damper_model == DAMPER_MODEL_MR) y[m->n_tree + S_MR_U] = cmd->damper * m->p.mr_v_max;
    if (m->p.damper_model == DAMPER_MODEL_ACTIVE && m->actuator_rate > 0.0) y[m->n_tree + S_ACT_F] = cmd->force;
}

static double damper_horizontal_distance(const Model *m)
{
    return m->p.MH / m->tan_theta;
}

static double damper_angle(const Model *m, double x1)
{
    if (m->p.damper_mount == DAMPER_MOUNT_FIXED_ANGLE) return m->p.theta;
    return pm_atan((m->p.MH + x1) / damper_horizontal_distance(m));
}

/* sin(theta(x1)) without trigonometry: with q = (MH + x1)/HD = tan(theta),
 * sin(atan q) = q / sqrt(1 + q^2). */
static double damper_sine(const Model *m, double x1)
{
    if (m->p.damper_mount == DAMPER_MOUNT_FIXED_ANGLE) return m->sin_theta;
    const double q = (m->p.MH + x1) * m->tan_theta / m->p.MH;
    return q / sqrt(1.0 + q * q);
}

/* Extension of the damper along its axis from mid-ride. Variable angle:
 * L(x1) - L0 with L = sqrt(HD^2 + (MH + x1)^2), written without the
 * cancellation of the difference. */
static double damper_axial_displacement(const Model *m, double x1)
{
    if (m->p.damper_mount == DAMPER_MOUNT_FIXED_ANGLE) return x1 * m->sin_theta;
    const double hd = damper_horizontal_distance(m), q = m->p.MH + x1;
    return x1 * (2.0 * m->p.MH + x1) / (sqrt(hd * hd + q * q) + m->damper_length);
}

/* The modified Bouc-Wen model of an MR damper (Spencer, Dyke, Sain and
 * Carlson 1997, their eqs. 10-15) along the damper axis: x the axial
 * extension, v its rate, the states y (internal displacement), z
 * (evolutionary variable) and u (the coil's input after its first-order
 * lag towards command * mr_v_max). Returns the axial force (positive
 * resisting extension, the static preload k1 x0 left to the equilibrium)
 * and, if dy is not NULL, the rates of the three states. Every force
 * coefficient carries mr_force_scale; y's rate is a ratio of them, so the
 * scale leaves the hysteresis shape alone. */
static double mr_damper(const Model *m, const double *y, double x, double v, double command, double *dy)
{
    const ModelParams *p = &m->p;
    const double *s = y + m->n_tree;
    const double u = s[S_MR_U], z = s[S_MR_Z];
    const double alpha = p->mr_alpha_a + p->mr_alpha_b * u;
    const double c0 = p->mr_c0a + p->mr_c0b * u, c1 = p->mr_c1a + p->mr_c1b * u;
    const double ydot = (alpha * z + c0 * v + p->mr_k0 * (x - s[S_MR_Y])) / (c0 + c1);
    if (dy) {
        const double rel = v - ydot, az = fabs(z);
        double zn1 = 1.0; /* |z|^(n-1), an integer power: the same on every CPU */
        for (int i = 1; i < p->mr_n; i++) zn1 *= az;
        dy[S_MR_Y] = ydot;
        dy[S_MR_Z] = -p->mr_gamma * fabs(rel) * z * zn1 - p->mr_beta * rel * zn1 * az + p->mr_A * rel;
        dy[S_MR_U] = -p->mr_eta * (u - command * p->mr_v_max);
    }
    return p->mr_force_scale * (c1 * ydot + p->mr_k1 * x);
}

/* The actuator's force on ms: the command (or its first-order lag). Its
 * stroke ends at the stops: pushing further into the stop in contact, the
 * force fades linearly to 0 over actuator_stop_depth of stop compression
 * (continuous in the travel, so a steady push settles on the stop). */
static double actuator_force(const Model *m, const ModelModes *md, const double *y, const ModelCommand *cmd)
{
    const double F = m->actuator_rate > 0.0 ? y[m->n_tree + S_ACT_F] : cmd->force;
    if (!((md->stop > 0 && F > 0.0) || (md->stop < 0 && F < 0.0))) return F;
    const double depth = md->stop * y[S_X1] - m->p.beta; /* stop compression, >= 0 in contact */
    return depth >= m->p.actuator_stop_depth ? 0.0 : F * (1.0 - depth / m->p.actuator_stop_depth);
}

static double spring_force(const ModelParams *p, int stop, double x1)
{
    /* Continuous at the stops; the mode, not the state, picks the branch so
     * that the integrator sees one smooth function within a step. */
    switch (stop) {
    case 1: return p->K1A * p->beta + p->K1B_ext * (x1 - p->beta);
    case -1: return -p->K1A * p->beta + p->K1B_comp * (x1 + p->beta);
    default: return p->K1A * x1;
    }
}

static double damper_axial_force(const ModelParams *p, int stage, double vr)
{
    switch (stage) {
    case 1: return p->C1A * p->Vs + p->C1B * (vr - p->Vs);
    case -1: return -p->C1A * p->Vs + p->C1B * (vr + p->Vs);
    default: return p->C1A * vr;
    }
}

void model_evaluate(const Model *m, const ModelModes *md, const double *y, double a0, const ModelCommand *cmd,
                    ModelEval *e)
{
    const ModelParams *p = &m->p;
    const double x1 = y[S_X1], v1 = y[S_V1];
    const int active = p->damper_model == DAMPER_MODEL_ACTIVE;

    const double s = damper_sine(m, x1);
    e->Fk = spring_force(p, md->stop, x1);
    e->vr = v1 * s;
    if (p->damper_model == DAMPER_MODEL_MR)
        e->F_axial = mr_damper(m, y, damper_axial_displacement(m, x1), e->vr, cmd->damper, e->dy + m->n_tree);
    else
        e->F_axial = damper_axial_force(p, md->damper, e->vr);
    e->Fd = e->F_axial * s;
    e->Fa = active ? actuator_force(m, md, y, cmd) : 0.0;
    body_tree_evaluate(&m->tree, y, &e->body);
    const double Fc = e->body.Fc;

    /* The passive seat's expressions stay as they were, operation for
     * operation: its results are pinned to the bit. */
    if (md->friction == FRICTION_STICK) {
        /* Locked: ms moves with the floor and friction supplies what it takes. */
        e->a1 = a0;
        e->Ff = active ? Fc - e->Fk - e->Fd - p->ms * a0 + e->Fa : Fc - e->Fk - e->Fd - p->ms * a0;
    } else {
        e->Ff = md->friction * p->FCD;
        e->a1 = active ? (-(e->Fk + e->Fd + e->Ff) + Fc + e->Fa) / p->ms : (-(e->Fk + e->Fd + e->Ff) + Fc) / p->ms;
    }
    e->Fs = e->Fk + e->Fd + e->Ff;

    e->dy[S_X1] = md->friction == FRICTION_STICK ? 0.0 : v1;
    e->dy[S_V1] = md->friction == FRICTION_STICK ? 0.0 : e->a1 - a0;
    body_tree_derivatives(&m->tree, y, &e->body, e->a1, e->dy);
    if (active) {
        double *d = e->dy + m->n_tree;
        d[S_ACT_F] = m->actuator_rate > 0.0 ? m->actuator_rate * (cmd->force - y[m->n_tree + S_ACT_F]) : 0.0;
        const double power = e->Fa * e->dy[S_X1];
        d[S_ACT_E] = power > 0.0 ? power : 0.0;
    }
}

void model_outputs(const Model *m, const ModelModes *md, const double *y, double a0, const ModelCommand *cmd,
                   double v0, ModelOutputs *o)
{
    const BodyTree *t = &m->tree;
    ModelEval e;
    model_evaluate(m, md, y, a0, cmd, &e);
    o->a_seat = body_tree_seat_acceleration(t, y, &e.body, e.a1);
    o->a_suspension = e.a1;
    o->travel = y[S_X1];
    o->travel_velocity = y[S_V1];
    o->cushion_deflection = body_tree_cushion_deflection(t, y);
    o->contact_deflection = body_tree_contact_deflection(t, y);
    o->a_body0 = e.body.a[0];
    double *deflection[TREE_MAX_BODIES] = {&o->body1_deflection, &o->body2_deflection, &o->body3_deflection,
                                           &o->body4_deflection, &o->body5_deflection};
    double *acceleration[TREE_MAX_BODIES] = {&o->a_body1, &o->a_body2, &o->a_body3, &o->a_body4, &o->a_body5};
    for (int i = 0; i < TREE_MAX_BODIES; i++) {
        const int present = i < t->n;
        *deflection[i] = present ? y[S_BODY + 2 * i] : 0.0;
        *acceleration[i] = present ? e.body.a[i + 1] : 0.0;
    }
    o->F_spring = e.Fk;
    o->F_damper = e.Fd;
    o->F_friction = e.Ff;
    o->F_cushion = e.body.Fc;
    o->F_suspension = e.Fs;
    o->damper_angle = damper_angle(m, y[S_X1]);
    o->HD = damper_horizontal_distance(m);
    o->stop_contact = md->stop;
    o->stop_impacts = md->stop_impacts;
    o->damper_stage = md->damper != 0;
    o->friction_locked = md->friction == FRICTION_STICK;
    o->v_floor = v0;
    o->v_suspension = v0 + y[S_V1];
    o->v_seat = o->v_suspension + body_tree_seat_relative_velocity(t, y, &e.body);
    o->F_actuator = e.Fa;
    o->actuator_power = e.Fa * e.dy[S_X1];
    o->actuator_energy = m->p.damper_model == DAMPER_MODEL_ACTIVE ? y[m->n_tree + S_ACT_E] : 0.0;
    o->damper_velocity = e.vr;
    o->F_damper_axial = e.F_axial;
    o->command_saturated = 0; /* counted by the instance */
}

double model_holding_force(const Model *m, const ModelModes *md, const double *y, double a0,
                           const ModelCommand *cmd)
{
    /* ms z1'' = -(Fk + Fd + Ff) + Fc [+ Fa] with z1'' = a0 and x1' = 0, so
     * the passive Fd = 0 (the MR damper's hysteretic force is not). Fc
     * depends on the state only. */
    double xp_rate;
    const double H =
        body_tree_cushion_force(&m->tree, y, &xp_rate) - spring_force(&m->p, md->stop, y[S_X1]) - m->p.ms * a0;
    switch (m->p.damper_model) {
    case DAMPER_MODEL_MR: {
        const double x1 = y[S_X1];
        return H - mr_damper(m, y, damper_axial_displacement(m, x1), 0.0, cmd->damper, NULL) * damper_sine(m, x1);
    }
    case DAMPER_MODEL_ACTIVE: return H + actuator_force(m, md, y, cmd);
    default: return H;
    }
}

static int stop_region(const ModelParams *p, double x1)
{
    return x1 > p->beta ? 1 : (x1 < -p->beta ? -1 : 0);
}

static int damper_stage(const Model *m, double x1, double v1)
{
    if (m->p.damper_model == DAMPER_MODEL_MR) return 0; /* no bleed/blow-off damper */
    const double vr = v1 * damper_sine(m, x1);
    return vr > m->p.Vs ? 1 : (vr < -m->p.Vs ? -1 : 0);
}

/* Friction mode of a suspension at zero travel rate: locked if the static
 * friction can hold it, else sliding in the direction of the net force. */
static int friction_at_rest(const Model *m, const ModelModes *md, const double *y, double a0,
                            const ModelCommand *cmd)
{
    const double H = model_holding_force(m, md, y, a0, cmd);
    if (fabs(H) <= m->p.stiction_ratio * m->p.FCD) return FRICTION_STICK;
    return H > 0.0 ? FRICTION_SLIP_POS : FRICTION_SLIP_NEG;
}

void model_initial_modes(const Model *m, const double *y, double a0, const ModelCommand *cmd, ModelModes *md)
{
    md->stop = stop_region(&m->p, y[S_X1]);
    md->damper = damper_stage(m, y[S_X1], y[S_V1]);
    md->stop_impacts = 0;
    if (y[S_V1] == 0.0)
        md->friction = friction_at_rest(m, md, y, a0, cmd);
    else
        md->friction = y[S_V1] > 0.0 ? FRICTION_SLIP_POS : FRICTION_SLIP_NEG;
}

int model_friction_mode_for_input(const Model *m, const ModelModes *md, const double *y, double a0,
                                  const ModelCommand *cmd)
{
    if (md->friction != FRICTION_STICK) return md->friction;
    return friction_at_rest(m, md, y, a0, cmd);
}

void model_rhs(void *ctx, double t, const double *y, double *dydt)
{
    const ModelContext *c = (const ModelContext *)ctx;
    ModelEval e;
    model_evaluate(&c->m, &c->modes, y, model_input(c, t), &c->cmd, &e);
    const int n = model_state_count(&c->m);
    for (int i = 0; i < n; i++) dydt[i] = e.dy[i];
}

void model_guards(void *ctx, double t, const double *y, double *g)
{
    const ModelContext *c = (const ModelContext *)ctx;
    const ModelParams *p = &c->m.p;
    const ModelModes *md = &c->modes;
    const double x1 = y[S_X1], v1 = y[S_V1];

    switch (md->stop) {
    case 1: g[G_STOP_A] = x1 - p->beta; g[G_STOP_B] = 1.0; break;
    case -1: g[G_STOP_A] = -p->beta - x1; g[G_STOP_B] = 1.0; break;
    default: g[G_STOP_A] = x1 + p->beta; g[G_STOP_B] = p->beta - x1; break;
    }

    const double vr = v1 * damper_sine(&c->m, x1);
    switch (p->damper_model == DAMPER_MODEL_MR ? 2 : md->damper) {
    case 2: g[G_DAMPER_A] = g[G_DAMPER_B] = 1.0; break; /* the MR damper has no stages */
    case 1: g[G_DAMPER_A] = vr - p->Vs; g[G_DAMPER_B] = 1.0; break;
    case -1: g[G_DAMPER_A] = -p->Vs - vr; g[G_DAMPER_B] = 1.0; break;
    default: g[G_DAMPER_A] = p->Vs + vr; g[G_DAMPER_B] = p->Vs - vr; break;
    }

    switch (md->friction) {
    case FRICTION_STICK: {
        const double H = model_holding_force(&c->m, md, y, model_input(c, t), &c->cmd);
        const double FCS = p->stiction_ratio * p->FCD;
        g[G_FRICTION_A] = FCS + H;
        g[G_FRICTION_B] = FCS - H;
        break;
    }
    default:
        /* Sliding ends when the travel rate changes sign; starting from exactly
         * zero after break-away is not a crossing (the solver fires on < 0). */
        g[G_FRICTION_A] = md->friction * v1;
        g[G_FRICTION_B] = 1.0;
        break;
    }
}

int model_check_modes(const Model *m, const ModelModes *md, const double *y, char *msg, size_t len)
{
    const double v1 = y[S_V1];
    if (md->friction == FRICTION_STICK ? v1 != 0.0 : md->friction * v1 < 0.0) {
        snprintf(msg, len, "FMU state: friction %s while the travel rate is %g m/s",
                 md->friction == FRICTION_STICK ? "locked" : (md->friction > 0 ? "sliding up" : "sliding down"), v1);
        return 1;
    }
    /* The stop and damper switching surfaces are those the integrator keeps
     * non-negative (the friction ones depend on the input, set later). */
    ModelContext c;
    c.m = *m;
    c.modes = *md;
    c.u = c.du = c.t_u = 0.0;
    c.cmd.damper = c.cmd.force = 0.0;
    double g[MODEL_N_GUARDS];
    model_guards(&c, 0.0, y, g);
    if (g[G_STOP_A] < 0.0 || g[G_STOP_B] < 0.0) {
        snprintf(msg, len, "FMU state: stop contact %d does not agree with the travel %g m (beta = %g m)", md->stop,
                 y[S_X1], m->p.beta);
        return 1;
    }
    if (g[G_DAMPER_A] < 0.0 || g[G_DAMPER_B] < 0.0 || (m->p.damper_model == DAMPER_MODEL_MR && md->damper != 0)) {
        snprintf(msg, len, "FMU state: damper stage %d does not agree with the travel rate %g m/s", md->damper, v1);
        return 1;
    }
    return 0;
}

int model_switch(void *ctx, double t, double *y)
{
    ModelContext *c = (ModelContext *)ctx;
    const Model *m = &c->m;
    ModelModes *md = &c->modes;
    double g[MODEL_N_GUARDS];
    int changed = 0;

    model_guards(ctx, t, y, g);

    /* Order matters: the stop region sets the spring force the friction
     * decision needs, and a locking suspension zeroes the rate the damper
     * stage depends on. */
    if (g[G_STOP_A] < 0.0 || g[G_STOP_B] < 0.0) {
        const int region = stop_region(&m->p, y[S_X1]);
        if (region != 0 && md->stop == 0) md->stop_impacts++;
        if (region != md->stop) changed |= 1;
        md->stop = region;
    }
    if (g[G_FRICTION_A] < 0.0 || g[G_FRICTION_B] < 0.0) {
        /* The travel rate has just crossed zero (sliding) or the holding force
         * has just left the static limit (locked). Either way the rate is zero
         * here up to the location tolerance; make it exact. */
        y[S_V1] = 0.0;
        const int mode = friction_at_rest(m, md, y, model_input(c, t), &c->cmd);
        if (md->friction == FRICTION_STICK && mode == FRICTION_STICK) {
            /* The located state sits a hair past the limit: break away towards it. */
            md->friction = g[G_FRICTION_A] < 0.0 ? FRICTION_SLIP_NEG : FRICTION_SLIP_POS;
        } else {
            md->friction = mode;
        }
        changed |= 4;
    }
    if (g[G_DAMPER_A] < 0.0 || g[G_DAMPER_B] < 0.0 || (changed & 4)) {
        const int stage = damper_stage(m, y[S_X1], y[S_V1]);
        if (stage != md->damper) changed |= 2;
        md->damper = stage;
    }
    return changed;
}
