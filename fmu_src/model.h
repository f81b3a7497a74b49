/* Physics of the seat-suspension-driver model (../shared/MODEL.md):
 * parameters, forces, derivatives and the hybrid modes with their switching
 * surfaces. No FMI and no integrator here. */
#ifndef SEAT_MODEL_H
#define SEAT_MODEL_H

#include <stddef.h>

/* Only the fmi2* functions leave the shared library, whichever build system
 * compiles these sources (our build_fmu.py or fmpy/CMake). */
#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

enum { DRIVER_RIGID = 1, DRIVER_ONE_DOF = 2, DRIVER_TWO_DOF = 3 };
#define RIGID_LOAD_KG 56.2 /* start value of m0: the thesis's laboratory load */
enum { MOUNT_FIXED_ANGLE = 1, MOUNT_VARIABLE_ANGLE = 2 };

/* State vector layout: relative coordinates (MODEL.md section 2) and rates.
 * Only the first model_state_count() entries are used. */
enum {
    S_X1 = 0, S_V1, /* suspension travel and its rate */
    S_X2, S_V2,     /* cushion deflection */
    S_X3, S_V3,     /* body mass m1 relative to m0 */
    S_X4, S_V4,     /* body mass m2 relative to m0 */
    MODEL_MAX_STATES
};

/* Switching surfaces, two per hybrid component. Each is >= 0 while the
 * current mode is valid; the mode changes when one becomes negative. */
enum { G_STOP_A = 0, G_STOP_B, G_DAMPER_A, G_DAMPER_B, G_FRICTION_A, G_FRICTION_B, MODEL_N_GUARDS };

typedef struct {
    double m0, ms, m1, m2, K1, C1, K2, C2;
    double Kc, Cc, K1A, K1B_ext, K1B_comp, beta, theta, MH;
    double C1A, C1B, Vs, FCD, stiction_ratio;
    /* body tree (driver 4): stored, not yet simulated */
    int body_count, body_parent[5];
    double body_mass[5], body_k[5], body_c[5], contact_k, contact_c;
    int driver;       /* DRIVER_* */
    int damper_mount; /* MOUNT_* */
    /* derived by model_prepare(), not parameters: the integrator's hot path
     * needs them millions of times */
    double sin_theta, tan_theta;
} ModelParams;

enum { FRICTION_SLIP_NEG = -1, FRICTION_STICK = 0, FRICTION_SLIP_POS = 1 };

typedef struct {
    int stop;         /* -1 compression stop, 0 free travel, +1 extension stop */
    int damper;       /* -1 / +1 blow-off in compression / extension, 0 bleed */
    int friction;     /* FRICTION_* */
    int stop_impacts; /* entries into either stop so far */
} ModelModes;

/* Everything the outputs need, computed from one state, mode and input. */
typedef struct {
    double Fk, Fd, Ff, Fc, Fs;  /* spring+stops, damper (vertical), friction, cushion, total suspension */
    double a1, a2, a3, a4;      /* absolute accelerations z1'' .. z4'' */
    double dy[MODEL_MAX_STATES];
} ModelEval;

/* The model as the integrator sees it: parameters, current modes and the
 * floor acceleration over the current communication step,
 * a0(t) = u + du (t - t_u). */
typedef struct {
    ModelParams p;
    ModelModes modes;
    double u, du, t_u;
} ModelContext;

void model_default_params(ModelParams *p);
/* Computes the derived fields; call once the parameters are final. */
void model_prepare(ModelParams *p);
double model_damper_angle(const ModelParams *p, double x1);
int model_state_count(const ModelParams *p);
double model_damper_horizontal_distance(const ModelParams *p);

/* Checks every parameter; on failure returns nonzero and writes a message
 * naming the parameter and its value. */
int model_check_params(const ModelParams *p, char *msg, size_t msg_len);

double model_input(const ModelContext *c, double t);
void model_evaluate(const ModelParams *p, const ModelModes *m, const double *y, double a0, ModelEval *out);

/* The friction force that keeps the suspension locked (x1' = 0, x1'' = 0). */
double model_holding_force(const ModelParams *p, const ModelModes *m, const double *y, double a0);

/* Modes at rest at static equilibrium with input a0 (used at initialisation). */
void model_initial_modes(const ModelParams *p, const double *y, double a0, ModelModes *m);

/* At a communication point the input may jump: a locked suspension breaks
 * away if the new input needs more than the static friction. Returns the
 * friction mode valid for this state and input. */
int model_friction_mode_for_input(const ModelParams *p, const ModelModes *m, const double *y, double a0);

/* Callbacks for the integrator (ctx is a ModelContext). */
void model_rhs(void *ctx, double t, const double *y, double *dydt);
void model_guards(void *ctx, double t, const double *y, double *g);
/* Called with the state just past a located switching surface: sets the new
 * modes (and the exact zero velocity of a locking suspension). Returns a
 * bitmask of the components that changed (1 stop, 2 damper, 4 friction). */
int model_switch(void *ctx, double t, double *y);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
