/* The instance services both FMI API files use (fmu_instance.h): logging,
 * memory, lifecycle, the experiment and the communication step over the
 * model (model.c, body_tree.c) and the integrator (solver.c). It knows no
 * FMI version: the API files check each call's state and forward here. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_instance.h"
#include "fmu_registry.h"
#include "fmu_vars.h"

const char *const COMMAND_NAMES[N_COMMANDS] = {"damper_command", "actuator_force"};

/* ---- logging ---------------------------------------------------------- */

void fmu_log(Instance *inst, FmuStatus status, int category, const char *fmt, ...)
{
    if (!inst->log_adapter) return;
    /* Errors and warnings are always reported: they carry the reason a call failed. */
    if (category != LOG_logStatusError && category != LOG_logStatusWarning && !inst->log_on[category]) return;
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    inst->log_adapter(inst, status, LOG_CATEGORY_NAMES[category], msg);
}

FmuStatus fmu_fail(Instance *inst, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    inst->state = ST_ERROR;
    fmu_log(inst, FMU_ERROR, LOG_logStatusError, "%s", msg);
    return FMU_ERROR;
}

Instance *fmu_check(void *c, const char *function, int allowed)
{
    Instance *inst = (Instance *)c;
    if (!registry_has(inst, HANDLE_INSTANCE)) return NULL; /* never read through a dead handle */
    if (!(inst->state & allowed)) {
        static const char *const names[] = {"instantiated", "initialization mode", "stepping", "terminated",
                                            "error", "fatal", "step failed", "intermediate update"};
        const char *sname = "unknown";
        for (int b = 0; b < 8; b++)
            if (inst->state == 1 << b) sname = names[b];
        fmu_fail(inst, "%s is not allowed in state %s", function, sname);
        return NULL;
    }
    fmu_log(inst, FMU_OK, LOG_logCalls, "%s", function);
    return inst;
}

/* ---- memory ----------------------------------------------------------- */

void *fmu_alloc(const Instance *inst, size_t n)
{
    return inst->alloc ? inst->alloc(1, n) : calloc(1, n);
}

void fmu_free(const Instance *inst, void *p)
{
    if (!p) return;
    if (inst->release)
        inst->release(p);
    else
        free(p);
}

/* ---- the model in the integrator -------------------------------------- */

static void sys_rhs(void *ctx, double t, const double *y, double *dydt)
{
    model_rhs(&((Instance *)ctx)->mc, t, y, dydt);
}

static void sys_guards(void *ctx, double t, const double *y, double *g)
{
    model_guards(&((Instance *)ctx)->mc, t, y, g);
}

static int sys_switch(void *ctx, double t, double *y)
{
    Instance *inst = (Instance *)ctx;
    const ModelModes before = inst->mc.modes;
    const int changed = model_switch(&inst->mc, t, y);
    const ModelModes *m = &inst->mc.modes;
    /* an impact inside the step, not one settled at its start */
    if (m->stop_impacts > before.stop_impacts && t > inst->mc.t_u) inst->impact_started = 1;
    if (inst->log_on[LOG_logEvents] && changed)
        fmu_log(inst, FMU_OK, LOG_logEvents,
                "t = %.12g s: stop %d -> %d, damper stage %d -> %d, friction %s -> %s (travel %.6g m)", t,
                before.stop, m->stop, before.damper, m->damper, before.friction == 0 ? "locked" : "sliding",
                m->friction == 0 ? "locked" : "sliding", y[S_X1]);
    return changed;
}

/* At each accepted point inside a step: FMI 3.0's intermediate update (the
 * outputs there), then whether to return early at a stop impact. */
static int sys_after_step(void *ctx, int switched)
{
    Instance *inst = (Instance *)ctx;
    if (inst->intermediate_adapter) {
        const double u_out = inst->u_out, v_floor = inst->v_floor; /* both at the step's start */
        inst->u_out = model_input(&inst->mc, inst->solver.t);
        inst->v_floor = model_floor_velocity(&inst->mc, v_floor, inst->solver.t);
        inst->state = ST_INTERMEDIATE;
        inst->intermediate_adapter(inst, inst->solver.t);
        inst->v_floor = v_floor;
        if (inst->state != ST_INTERMEDIATE) return SOLVER_STOPPED; /* a call in the callback failed */
        inst->state = ST_STEP;
        inst->u_out = u_out;
    }
    return switched && inst->early_return_allowed && inst->impact_started ? SOLVER_RETURNED_EARLY : 0;
}

static OdeSystem ode_system(Instance *inst)
{
    OdeSystem sys;
    sys.n = model_state_count(&inst->mc.m);
    sys.ng = MODEL_N_GUARDS;
    sys.rhs = sys_rhs;
    sys.guards = sys_guards;
    sys.on_switch = sys_switch;
    sys.after_step = sys_after_step;
    sys.ctx = inst;
    return sys;
}

double fmu_effective_rtol(const Instance *inst)
{
    const double rtol = inst->mc.m.p.rtol;
    return inst->importer_rtol > 0.0 ? fmin(rtol, inst->importer_rtol) : rtol;
}

/* At rest at static equilibrium at the start time, modes from the input. */
static void set_initial_state(Instance *inst)
{
    memset(inst->solver.y, 0, sizeof inst->solver.y);
    inst->solver.t = inst->t_start;
    inst->solver.h = 0.0;
    inst->solver.steps = inst->solver.rejected = inst->solver.switches = 0;
    inst->solver.rtol = fmu_effective_rtol(inst);
    inst->solver.atol = inst->mc.m.p.atol;
    inst->mc.u = inst->u;
    inst->mc.du = 0.0;
    inst->mc.t_u = inst->t_start;
    model_command(&inst->mc.m.p, inst->command_in[CMD_DAMPER], inst->command_in[CMD_FORCE], &inst->mc.cmd);
    model_initial_state(&inst->mc.m, &inst->mc.cmd, inst->solver.y);
    model_initial_modes(&inst->mc.m, inst->solver.y, inst->u, &inst->mc.cmd, &inst->mc.modes);
    inst->u_out = inst->u;
    inst->v_floor = 0.0;
    inst->command_saturated = 0;
}

static void set_defaults(Instance *inst)
{
    const ModelParams start = MODEL_PARAMS_DEFAULTS; /* the XML's start values */
    inst->mc.m.p = start;
    model_prepare(&inst->mc.m);
    inst->u = 0.0;
    inst->du = 0.0;
    inst->du_set = 0;
    for (int i = 0; i < N_COMMANDS; i++) inst->command_in[i] = 0.0;
    inst->t_start = 0.0;
    inst->t_stop = 0.0;
    inst->stop_defined = 0;
    inst->importer_rtol = 0.0;
    for (int i = 0; i < N_LOG_CATEGORIES; i++) inst->log_on[i] = inst->logging_at_instantiate;
    set_initial_state(inst);
}

/* ---- lifecycle -------------------------------------------------------- */

Instance *fmu_instantiate(const Instance *proto, const char *name, int logging_on)
{
    Instance *inst = (Instance *)fmu_alloc(proto, sizeof(Instance));
    if (!inst) return NULL;
    memset(inst, 0, sizeof *inst);
    inst->env = proto->env;
    inst->importer_logger = proto->importer_logger;
    inst->log_adapter = proto->log_adapter;
    inst->alloc = proto->alloc;
    inst->release = proto->release;
    inst->early_return_allowed = proto->early_return_allowed;
    inst->importer_intermediate = proto->importer_intermediate;
    inst->intermediate_adapter = proto->intermediate_adapter;
    inst->rate_is_input = proto->rate_is_input;
    inst->name = (char *)fmu_alloc(proto, strlen(name) + 1);
    if (!inst->name) {
        fmu_free(proto, inst);
        return NULL;
    }
    strcpy(inst->name, name);
    inst->logging_at_instantiate = logging_on ? 1 : 0;
    set_defaults(inst);
    inst->state = ST_INSTANTIATED;
    if (registry_add(inst, HANDLE_INSTANCE)) {
        fmu_free(proto, inst->name);
        fmu_free(proto, inst);
        return NULL;
    }
    return inst;
}

void fmu_free_instance(Instance *inst, void (*release)(Instance *inst))
{
    if (registry_has(inst, HANDLE_INSTANCE) && inst->state == ST_INTERMEDIATE) {
        /* inside fmi3DoStep (its intermediate update callback): freeing now would pull the
         * instance from under the integrator; refused, and the step fails */
        fmu_fail(inst, "fmi3FreeInstance is not allowed in state intermediate update");
        return;
    }
    if (!registry_remove(inst, HANDLE_INSTANCE)) return; /* freed already, or never ours */
    if (release) release(inst);
    const Instance memory = *inst; /* the release callback outlives the instance */
    fmu_free(&memory, inst->name);
    fmu_free(&memory, inst);
}

FmuStatus fmu_set_debug_logging(Instance *inst, const char *function, int logging_on, size_t n,
                                const char *const categories[])
{
    if (n == 0) {
        for (int i = 0; i < N_LOG_CATEGORIES; i++) inst->log_on[i] = logging_on ? 1 : 0;
        return FMU_OK;
    }
    if (!categories) return fmu_fail(inst, "%s: categories is NULL", function);
    for (size_t k = 0; k < n; k++) {
        int found = -1;
        for (int i = 0; i < N_LOG_CATEGORIES; i++)
            if (categories[k] && strcmp(categories[k], LOG_CATEGORY_NAMES[i]) == 0) found = i;
        if (found < 0)
            return fmu_fail(inst, "%s: unknown log category %s", function, categories[k] ? categories[k] : "(null)");
        inst->log_on[found] = logging_on ? 1 : 0;
    }
    return FMU_OK;
}

FmuStatus fmu_setup_experiment(Instance *inst, const char *function, int tolerance_defined, double tolerance,
                               double start, int stop_defined, double stop)
{
    if (!isfinite(start)) return fmu_fail(inst, "%s: startTime = %g is not finite", function, start);
    if (stop_defined && !(stop >= start))
        return fmu_fail(inst, "%s: stopTime = %g is before startTime = %g", function, stop, start);
    if (tolerance_defined) {
        if (!(isfinite(tolerance) && tolerance > 0.0 && tolerance < 1.0))
            return fmu_fail(inst, "%s: tolerance = %g must be in (0, 1)", function, tolerance);
        /* The importer's tolerance can tighten our integrator, never loosen
         * a tighter rtol the user set: the tighter of the two is used. */
        inst->importer_rtol = tolerance;
    }
    inst->t_start = start;
    inst->stop_defined = stop_defined ? 1 : 0;
    inst->t_stop = stop;
    return FMU_OK;
}

FmuStatus fmu_enter_initialization(Instance *inst)
{
    inst->state = ST_INIT;
    return FMU_OK;
}

int fmu_check_settings(const Instance *inst, char *msg, size_t len)
{
    /* First what the model description states (finite, min/max), then the
     * model's own rules. */
    if (vars_check_parameters(&inst->mc.m.p, msg, len) || model_check_params(&inst->mc.m.p, msg, len)) return 1;
    if (!(inst->importer_rtol == 0.0 || (inst->importer_rtol > 0.0 && inst->importer_rtol < 1.0))) {
        snprintf(msg, len, "experiment tolerance %g must be in (0, 1)", inst->importer_rtol);
        return 1;
    }
    if (!isfinite(inst->t_start) || (inst->stop_defined && !(inst->t_stop >= inst->t_start))) {
        snprintf(msg, len, "start time %g / stop time %g are not a valid experiment", inst->t_start, inst->t_stop);
        return 1;
    }
    return 0;
}

FmuStatus fmu_exit_initialization(Instance *inst)
{
    char msg[256];
    if (fmu_check_settings(inst, msg, sizeof msg)) return fmu_fail(inst, "%s", msg);
    if (!isfinite(inst->u)) return fmu_fail(inst, "input a_floor = %g is not finite", inst->u);
    for (int i = 0; i < N_COMMANDS; i++)
        if (!isfinite(inst->command_in[i]))
            return fmu_fail(inst, "input %s = %g is not finite", COMMAND_NAMES[i], inst->command_in[i]);
    model_prepare(&inst->mc.m);
    set_initial_state(inst);
    inst->state = ST_STEP;
    if (model_warning(&inst->mc.m.p, msg, sizeof msg)) {
        fmu_log(inst, FMU_WARNING, LOG_logStatusWarning, "%s", msg);
        return FMU_WARNING;
    }
    return FMU_OK;
}

FmuStatus fmu_terminate(Instance *inst)
{
    inst->state = ST_TERMINATED;
    return FMU_OK;
}

FmuStatus fmu_reset(Instance *inst)
{
    set_defaults(inst);
    inst->state = ST_INSTANTIATED;
    return FMU_OK;
}

/* ---- co-simulation ---------------------------------------------------- */

FmuStatus fmu_set_input_derivatives(Instance *inst, const char *function, const unsigned int vr[], size_t nvr,
                                    const int order[], const double value[])
{
    if (nvr > 0 && (!vr || !order || !value)) return fmu_fail(inst, "%s: NULL array", function);
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != VR_a_floor && vr[i] != VR_damper_command && vr[i] != VR_actuator_force)
            return fmu_fail(inst, "%s: value reference %u is not a Real input", function, (unsigned)vr[i]);
        if (order[i] < 1) return fmu_fail(inst, "%s: order %d is not a derivative order", function, (int)order[i]);
    }
    FmuStatus status = FMU_OK;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != VR_a_floor) {
            /* the commands are held over a step, as a sampled controller's are */
            fmu_log(inst, FMU_WARNING, LOG_logStatusWarning,
                    "%s: derivative of input %s ignored (the commands are held over each step)", function,
                    COMMAND_NAMES[vr[i] == VR_damper_command ? CMD_DAMPER : CMD_FORCE]);
            status = FMU_WARNING;
        } else if (order[i] == 1) {
            inst->du = value[i];
            inst->du_set = 1;
        } else {
            /* The input is interpolated linearly; a higher order is ignored, not an error. */
            fmu_log(inst, FMU_WARNING, LOG_logStatusWarning,
                    "%s: derivative of order %d ignored (only order 1 is used)", function, (int)order[i]);
            status = FMU_WARNING;
        }
    }
    return status;
}

FmuStatus fmu_do_step(Instance *inst, const char *function, double t_c, double h, int *early)
{
    const double t = inst->solver.t;
    *early = 0;
    if (!(isfinite(h) && h > 0.0))
        return fmu_fail(inst, "%s: communicationStepSize = %g must be positive and finite", function, h);
    /* Importers that add up step sizes drift by rounding: accept that, but
     * never a mismatch that is a sizeable part of the step. */
    if (!(fabs(t_c - t) <= fmin(1e-9 * fmax(1.0, fabs(t)), 1e-2 * h)))
        return fmu_fail(inst, "%s: currentCommunicationPoint = %.17g differs from the FMU time %.17g", function,
                        t_c, t);
    const double t_end = t_c + h;
    if (!(t_end > t))
        return fmu_fail(inst, "%s: step %g s at t = %.17g s is below the time resolution", function, h, t);
    /* Time added up step by step drifts past the stop time by rounding:
     * allow that much. */
    if (inst->stop_defined && t_end > inst->t_stop + fmax(1e-9 * fmax(1.0, fabs(inst->t_stop)), 1e-6 * h))
        return fmu_fail(inst, "%s: step to %.17g s goes past the stop time %.17g s", function, t_end, inst->t_stop);
    if (!isfinite(inst->u))
        return fmu_fail(inst, "%s: input a_floor = %g at t = %g s is not finite", function, inst->u, t);
    if (inst->du_set && !isfinite(inst->du))
        return fmu_fail(inst, "%s: derivative of input a_floor = %g at t = %g s is not finite", function, inst->du,
                        t);
    for (int i = 0; i < N_COMMANDS; i++)
        if (!isfinite(inst->command_in[i]))
            return fmu_fail(inst, "%s: input %s = %g at t = %g s is not finite", function, COMMAND_NAMES[i],
                            inst->command_in[i], t);

    inst->mc.u = inst->u;
    inst->mc.du = inst->du_set ? inst->du : 0.0;
    inst->mc.t_u = t;
    const int saturated_before = inst->command_saturated;
    const double v_floor_before = inst->v_floor;
    inst->command_saturated +=
        model_command(&inst->mc.m.p, inst->command_in[CMD_DAMPER], inst->command_in[CMD_FORCE], &inst->mc.cmd);
    inst->impact_started = 0;
    const OdeSystem sys = ode_system(inst);
    const long steps0 = inst->solver.steps, rejected0 = inst->solver.rejected, switches0 = inst->solver.switches;
    /* The point the step starts from, to go back to if it is discarded. */
    const Solver before = inst->solver;
    const ModelModes modes_before = inst->mc.modes;
    const SolverStatus status = solver_advance(&inst->solver, &sys, t_end, inst->mc.m.p.max_internal_steps);
    if (status == SOLVER_TOO_MANY_STEPS || status == SOLVER_STEP_TOO_SMALL) {
        /* The integrator gave up, the model did not break: discard, so that
         * the master can restore a state saved before this step and retry
         * with a shorter one (FMI 2.0 stepFailed, FMI 3.0 discarded step).
         * The instance goes back to the step's start, the last successful
         * time. */
        const double t_stopped = inst->solver.t;
        inst->solver = before;
        inst->mc.modes = modes_before;
        inst->command_saturated = saturated_before;
        inst->state = ST_STEP_FAILED;
        fmu_log(inst, FMU_DISCARD, LOG_logStatusWarning,
                "%s from t = %.12g s, step %g s: discarded at t = %.12g s: %s; restore a state saved "
                "before the step and retry with a shorter one",
                function, t, h, t_stopped, solver_status_text(status));
        return FMU_DISCARD;
    }
    inst->v_floor = model_floor_velocity(&inst->mc, v_floor_before, inst->solver.t);
    if (status == SOLVER_RETURNED_EARLY) {
        /* At the start of a stop impact (FMI 3.0 early return): the
         * instance's time is the contact, where the next step starts. */
        *early = 1;
        inst->u_out = model_input(&inst->mc, inst->solver.t);
        /* the next step starts here: on the same input line, unless set anew */
        if (inst->rate_is_input) inst->u = inst->u_out;
    } else if (status == SOLVER_STOPPED) {
        return FMU_ERROR; /* the refused call logged why and left the instance in the error state */
    } else if (status != SOLVER_OK) {
        return fmu_fail(inst, "%s from t = %.12g s, step %g s: stopped at t = %.12g s: %s", function, t, h,
                        inst->solver.t, solver_status_text(status));
    } else {
        inst->solver.t = t_end; /* exactly, whatever rounding the sum of internal steps had */
        inst->v_floor = model_floor_velocity(&inst->mc, v_floor_before, t_end);
        inst->u_out = model_input(&inst->mc, t_end);
        if (!inst->rate_is_input) inst->du_set = 0; /* FMI 2.0: a derivative is for one step */
    }
    if (inst->log_on[LOG_logSolver])
        fmu_log(inst, FMU_OK, LOG_logSolver, "t = %.12g s: %ld steps, %ld rejected, %ld switches%s",
                inst->solver.t, inst->solver.steps - steps0, inst->solver.rejected - rejected0,
                inst->solver.switches - switches0, *early ? " (returned early at a stop impact)" : "");
    return FMU_OK;
}
