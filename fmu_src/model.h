/* Physics of the seat-suspension-driver model: the suspension (spring and
 * stops, inclined bleed/blow-off damper or MR damper, an optional force
 * actuator, stick-slip friction) between the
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

/* The damper models' states follow the body tree's (damper_model = 1 has
 * none, so that the passive seat integrates exactly the states it always
 * had): MR damper (2) the internal displacement y and the Bouc-Wen
 * variable z along the damper axis and the coil's filtered input u;
 * actuator (3) its lagged force and the energy it has delivered. */
enum { S_MR_Y = 0, S_MR_Z, S_MR_U, MR_STATES };
enum { S_ACT_F = 0, S_ACT_E, ACT_STATES };
#define MODEL_MAX_STATES (TREE_MAX_STATES + MR_STATES)

/* The parameters (generated from modelDescription.xml) and what
 * model_prepare() derives from them for the integrator's hot path. */
typedef struct {
    ModelParams p;
    double sin_theta, tan_theta;
    double damper_length; /* between the mounts at mid-ride (variable_angle) */
    double actuator_rate; /* 2 pi actuator_bandwidth */
    BodyTree tree;
    int n_tree; /* states of the body tree; the damper model's follow */
} Model;

/* The command inputs held over a communication step, saturated to their
 * ranges: the MR damper's (0..1) and the actuator's force (N). */
typedef struct {
    double damper, force;
} ModelCommand;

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
    double F_axial, vr;    /* damper force and velocity along its axis */
    double Fa;             /* actuator force on ms (vertical), after the stops */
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
    ModelCommand cmd;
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
/* The floor velocity at t from v0 at the step's start: the exact integral
 * of the piecewise linear input. */
double model_floor_velocity(const ModelContext *c, double v0, double t);
/* The commands as the damper model takes them from the inputs as set
 * (finite): saturated to their ranges; returns 1 if the input the damper
 * model uses was out of range. */
int model_command(const ModelParams *p, double damper_command, double actuator_force, ModelCommand *cmd);
/* The state at rest at static equilibrium, the damper model's states
 * settled on the commands (the coil at its input, the actuator at its force). */
void model_initial_state(const Model *m, const ModelCommand *cmd, double *y);
void model_evaluate(const Model *m, const ModelModes *md, const double *y, double a0, const ModelCommand *cmd,
                    ModelEval *out);
/* Every output of the model description at one state (v0: the floor
 * velocity; command_saturated is the instance's). */
void model_outputs(const Model *m, const ModelModes *md, const double *y, double a0, const ModelCommand *cmd,
                   double v0, ModelOutputs *o);

/* The friction force that keeps the suspension locked (x1' = 0, x1'' = 0). */
double model_holding_force(const Model *m, const ModelModes *md, const double *y, double a0,
                           const ModelCommand *cmd);

/* Modes at rest at static equilibrium with input a0 (used at initialisation). */
void model_initial_modes(const Model *m, const double *y, double a0, const ModelCommand *cmd, ModelModes *md);

/* At a communication point the input may jump: a locked suspension breaks
 * away if the new input needs more than the static friction. Returns the
 * friction mode valid for this state and input. */
int model_friction_mode_for_input(const Model *m, const ModelModes *md, const double *y, double a0,
                                  const ModelCommand *cmd);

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
