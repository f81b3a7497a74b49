/* Physics of the seat-suspension-driver model: the suspension (spring and
 * stops, inclined bleed/blow-off damper, stick-slip friction) between the
 * floor and the seat frame ms, with the body tree (body_tree.h) on the
 * cushion; forces, derivatives, the hybrid modes with their switching
 * surfaces and the parameter rules the model description cannot state. No
 * FMI and no integrator here. */
#ifndef SEAT_MODEL_H
#define SEAT_MODEL_H

#include <stddef.h>

#include "body_tree.h"
#include "parameters.h"

/* Only the fmi2* functions leave the shared library, whichever build system
 * compiles these sources (our build_fmu.py or fmpy/CMake). */
#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

/* Switching surfaces, two per hybrid component. Each is >= 0 while the
 * current mode is valid; the mode changes when one becomes negative. */
enum { G_STOP_A = 0, G_STOP_B, G_DAMPER_A, G_DAMPER_B, G_FRICTION_A, G_FRICTION_B, MODEL_N_GUARDS };

/* The parameters (generated from modelDescription.xml) and what
 * model_prepare() derives from them for the integrator's hot path. */
typedef struct {
    ModelParams p;
    double sin_theta, tan_theta;
    BodyTree tree;
} Model;

enum { FRICTION_SLIP_NEG = -1, FRICTION_STICK = 0, FRICTION_SLIP_POS = 1 };

typedef struct {
    int stop;         /* -1 compression stop, 0 free travel, +1 extension stop */
    int damper;       /* -1 / +1 blow-off in compression / extension, 0 bleed */
    int friction;     /* FRICTION_* */
    int stop_impacts; /* entries into either stop so far */
} ModelModes;

/* Everything the outputs need, computed from one state, mode and input. */
typedef struct {
    double Fk, Fd, Ff, Fs; /* spring+stops, damper (vertical), friction, total suspension */
    double a1;             /* suspension acceleration z1'' */
    TreeEval body;         /* cushion force and body accelerations */
    double dy[MODEL_MAX_STATES];
} ModelEval;

/* The model as the integrator sees it: parameters, current modes and the
 * floor acceleration over the current communication step,
 * a0(t) = u + du (t - t_u). */
typedef struct {
    Model m;
    ModelModes modes;
    double u, du, t_u;
} ModelContext;

/* Computes the derived fields; call once the parameters are final. */
void model_prepare(Model *m);
int model_state_count(const Model *m);

/* The rules the model description cannot state (strict positivity, the
 * mount geometry, the body tree); on failure returns nonzero and writes a
 * message naming the parameter and its value. */
int model_check_params(const ModelParams *p, char *msg, size_t msg_len);
/* A legal but suspicious parameter set: returns nonzero with the warning. */
int model_warning(const ModelParams *p, char *msg, size_t msg_len);

/* The modes of a state after integration agree with it (friction locked:
 * zero travel rate; sliding: rate in its direction; stop and damper stage
 * on their side of the switching surfaces). Nonzero with the reason if not. */
int model_check_modes(const Model *m, const ModelModes *md, const double *y, char *msg, size_t msg_len);

double model_input(const ModelContext *c, double t);
void model_evaluate(const Model *m, const ModelModes *md, const double *y, double a0, ModelEval *out);
/* Every output of the model description at one state. */
void model_outputs(const Model *m, const ModelModes *md, const double *y, double a0, ModelOutputs *o);

/* The friction force that keeps the suspension locked (x1' = 0, x1'' = 0). */
double model_holding_force(const Model *m, const ModelModes *md, const double *y, double a0);

/* Modes at rest at static equilibrium with input a0 (used at initialisation). */
void model_initial_modes(const Model *m, const double *y, double a0, ModelModes *md);

/* At a communication point the input may jump: a locked suspension breaks
 * away if the new input needs more than the static friction. Returns the
 * friction mode valid for this state and input. */
int model_friction_mode_for_input(const Model *m, const ModelModes *md, const double *y, double a0);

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
