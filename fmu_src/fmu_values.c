/* An instance's variables: getting and setting them as loops over the
 * variable table (fmu_vars.c), for both FMI API files; outputs evaluated
 * from the model's state once per call. */
#include <stddef.h>

#include "fmu_instance.h"
#include "fmu_vars.h"

void fmu_outputs(const Instance *inst, ModelOutputs *o)
{
    ModelModes md = inst->mc.modes;
    /* The commands as set now: the actuator's force acts at once (direct
     * feedthrough); inside a step (intermediate update) those of the step. */
    ModelCommand cmd = inst->mc.cmd;
    if (inst->state != ST_INTERMEDIATE)
        model_command(&inst->mc.m.p, inst->command_in[CMD_DAMPER], inst->command_in[CMD_FORCE], &cmd);
    if (inst->state == ST_INIT) { /* parameters may still change: the initial state with them */
        double y0[MODEL_MAX_STATES] = {0};
        model_initial_state(&inst->mc.m, &cmd, y0);
        model_initial_modes(&inst->mc.m, y0, inst->u_out, &cmd, &md);
        model_outputs(&inst->mc.m, &md, y0, inst->u_out, &cmd, 0.0, o);
        o->command_saturated = 0;
        return;
    }
    /* A locked suspension is checked against the input the importer has set
     * since (it may break away at once). */
    md.friction = model_friction_mode_for_input(&inst->mc.m, &md, inst->solver.y, inst->u_out, &cmd);
    model_outputs(&inst->mc.m, &md, inst->solver.y, inst->u_out, &cmd, inst->v_floor, o);
    o->command_saturated = inst->command_saturated;
}

#define BAD_ARRAY(vr, nvr, value) ((nvr) > 0 && (!(vr) || !(value)))

/* The value of v: parameters read directly, outputs evaluated once per call. */
static const void *value_of(Instance *inst, const VarInfo *v, ModelOutputs *out, int *have_out)
{
    if (v->causality == VC_PARAMETER) return (const char *)&inst->mc.m.p + v->offset;
    if (v->causality == VC_INPUT) /* a_floor, its rate (FMI 3.0), the commands (build_fmu.py's input_slot) */
        return v->offset == 0 ? &inst->u : (v->offset == 1 ? &inst->du : &inst->command_in[v->offset - 2]);
    if (v->causality == VC_INDEPENDENT) return &inst->solver.t; /* FMI 3.0's time */
    if (!*have_out) {
        fmu_outputs(inst, out);
        *have_out = 1;
    }
    return (const char *)out + v->offset;
}

static const char *const TYPE_NAMES[] = {"Real", "Integer", "Boolean"};

FmuStatus fmu_get_values(Instance *inst, const char *function, int type, const unsigned int vr[], size_t nvr,
                         void *value, size_t bool_size)
{
    if (BAD_ARRAY(vr, nvr, value)) return fmu_fail(inst, "%s: NULL array", function);
    ModelOutputs out;
    int have_out = 0;
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = vars_find(vr[i]);
        if (!v || v->type != type)
            return fmu_fail(inst, "%s: value reference %u is not a %s variable", function, (unsigned)vr[i],
                            TYPE_NAMES[type]);
        const void *src = value_of(inst, v, &out, &have_out);
        if (type == VT_REAL)
            ((double *)value)[i] = *(const double *)src;
        else if (type == VT_INTEGER)
            ((int *)value)[i] = *(const int *)src;
        else if (bool_size == 1)
            ((unsigned char *)value)[i] = *(const int *)src ? 1 : 0; /* FMI 3.0: bool */
        else
            ((int *)value)[i] = *(const int *)src ? 1 : 0;
    }
    return FMU_OK;
}

/* Values are stored as given; the end of initialisation checks the
 * parameters (vars_check_parameters, model_check_params) and the step
 * refuses a non-finite input, where the importer expects the failure. */
FmuStatus fmu_set_values(Instance *inst, const char *function, int type, const unsigned int vr[], size_t nvr,
                         const void *value, size_t bool_size)
{
    (void)bool_size; /* no settable Boolean */
    if (BAD_ARRAY(vr, nvr, value)) return fmu_fail(inst, "%s: NULL array", function);
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = vars_find(vr[i]);
        if (!v || v->type != type || !v->set_mask)
            return fmu_fail(inst, "%s: value reference %u is not a settable %s", function, (unsigned)vr[i],
                            TYPE_NAMES[type]);
        if (!(inst->state & v->set_mask))
            return fmu_fail(inst, "%s: parameter %s (value reference %u) is fixed after initialization", function,
                            v->name, (unsigned)vr[i]);
        if (v->causality == VC_INPUT && v->offset == 0) {
            inst->u = ((const double *)value)[i];
            inst->u_out = inst->u;
        } else if (v->causality == VC_INPUT && v->offset >= 2) { /* a command, held over the coming step */
            inst->command_in[v->offset - 2] = ((const double *)value)[i];
        } else if (v->causality == VC_INPUT) { /* FMI 3.0's a_floor_rate: kept until set again */
            inst->du = ((const double *)value)[i];
            inst->du_set = 1;
        } else {
            if (type == VT_REAL)
                *vars_real_parameter(&inst->mc.m.p, v) = ((const double *)value)[i];
            else
                *vars_integer_parameter(&inst->mc.m.p, v) = ((const int *)value)[i];
            /* What the model derives follows every change, so that outputs
             * never mix old and new parameters (and a restored copy, which
             * derives them afresh, shows the same). */
            model_prepare(&inst->mc.m);
        }
    }
    return FMU_OK;
}
