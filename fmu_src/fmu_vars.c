/* fmi2Get* and fmi2Set* as loops over the variable table generated from
 * modelDescription.xml; the table's min/max checks. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmu_instance.h"
#include "fmu_vars.h"
#include "variable_table.h"

size_t vars_count(void) { return N_VARIABLES; }

const VarInfo *vars_row(size_t i) { return &VARIABLES[i]; }

double *vars_real_parameter(ModelParams *p, const VarInfo *v)
{
    return (double *)(void *)((char *)p + v->offset);
}

int *vars_integer_parameter(ModelParams *p, const VarInfo *v)
{
    return (int *)(void *)((char *)p + v->offset);
}

static const VarInfo *find(fmi2ValueReference vr)
{
    if (vr > MAX_VALUE_REFERENCE || VARIABLE_ROW[vr] < 0) return NULL;
    return &VARIABLES[VARIABLE_ROW[vr]];
}

int vars_check_parameters(const ModelParams *p, char *msg, size_t len)
{
    for (size_t i = 0; i < N_VARIABLES; i++) {
        const VarInfo *v = &VARIABLES[i];
        if (v->causality != VC_PARAMETER) continue;
        if (v->type == VT_REAL) {
            const double x = *vars_real_parameter((ModelParams *)p, v);
            if (!isfinite(x)) {
                snprintf(msg, len, "parameter %s = %g %s is not finite", v->name, x, v->unit);
                return 1;
            }
            if ((v->has_min && x < v->min) || (v->has_max && x > v->max)) {
                if (v->has_max)
                    snprintf(msg, len, "parameter %s = %g %s is outside its range [%g, %g]", v->name, x, v->unit,
                             v->min, v->max);
                else
                    snprintf(msg, len, "parameter %s = %g %s is below its minimum %g", v->name, x, v->unit,
                             v->min);
                return 1;
            }
        } else {
            const int x = *vars_integer_parameter((ModelParams *)p, v);
            if ((v->has_min && x < v->min) || (v->has_max && x > v->max)) {
                if (v->codes)
                    snprintf(msg, len, "parameter %s = %d is not one of %s", v->name, x, v->codes);
                else if (v->has_max)
                    snprintf(msg, len, "parameter %s = %d is outside its range %g..%g", v->name, x, v->min, v->max);
                else
                    snprintf(msg, len, "parameter %s = %d is below its minimum %g", v->name, x, v->min);
                return 1;
            }
        }
    }
    return 0;
}

void fmu_outputs(const Instance *inst, ModelOutputs *o)
{
    ModelModes md = inst->mc.modes;
    if (inst->state == ST_INIT) { /* parameters may still change: the initial state with them */
        double y0[MODEL_MAX_STATES] = {0};
        model_initial_modes(&inst->mc.m, y0, inst->u_out, &md);
        model_outputs(&inst->mc.m, &md, y0, inst->u_out, o);
        return;
    }
    /* A locked suspension is checked against the input the importer has set
     * since (it may break away at once). */
    md.friction = model_friction_mode_for_input(&inst->mc.m, &md, inst->solver.y, inst->u_out);
    model_outputs(&inst->mc.m, &md, inst->solver.y, inst->u_out, o);
}

#define BAD_ARRAY(vr, nvr, value) ((nvr) > 0 && (!(vr) || !(value)))

/* The value of v: parameters read directly, outputs evaluated once per call. */
static const void *value_of(Instance *inst, const VarInfo *v, ModelOutputs *out, int *have_out)
{
    if (v->causality == VC_PARAMETER) return (const char *)&inst->mc.m.p + v->offset;
    if (v->causality == VC_INPUT) return &inst->u;
    if (!*have_out) {
        fmu_outputs(inst, out);
        *have_out = 1;
    }
    return (const char *)out + v->offset;
}

static const char *const TYPE_NAMES[] = {"Real", "Integer", "Boolean"};

static fmi2Status get_values(fmi2Component c, const char *function, int type, const fmi2ValueReference vr[],
                             size_t nvr, void *value)
{
    CHECK_NAMED(c, function, ST_READABLE);
    if (BAD_ARRAY(vr, nvr, value)) return fmu_fail(inst, "%s: NULL array", function);
    ModelOutputs out;
    int have_out = 0;
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = find(vr[i]);
        if (!v || v->type != type)
            return fmu_fail(inst, "%s: value reference %u is not a %s variable", function, (unsigned)vr[i],
                            TYPE_NAMES[type]);
        const void *src = value_of(inst, v, &out, &have_out);
        if (type == VT_REAL)
            ((fmi2Real *)value)[i] = *(const double *)src;
        else if (type == VT_INTEGER)
            ((fmi2Integer *)value)[i] = *(const int *)src;
        else
            ((fmi2Boolean *)value)[i] = *(const int *)src ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    return get_values(c, __func__, VT_REAL, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    return get_values(c, __func__, VT_INTEGER, vr, nvr, value);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    return get_values(c, __func__, VT_BOOLEAN, vr, nvr, value);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    CHECK(c, ST_READABLE);
    (void)value;
    if (nvr > 0) return fmu_fail(inst, "fmi2GetString: the FMU has no String variables (value reference %u)",
                                 vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

/* Values are stored as given; fmi2ExitInitializationMode checks the
 * parameters (vars_check_parameters, model_check_params) and fmi2DoStep
 * refuses a non-finite input, where the importer expects the failure. */
static fmi2Status set_values(fmi2Component c, const char *function, int type, const fmi2ValueReference vr[],
                             size_t nvr, const void *value)
{
    CHECK_NAMED(c, function, ST_INSTANTIATED | ST_INIT | ST_STEP);
    if (BAD_ARRAY(vr, nvr, value)) return fmu_fail(inst, "%s: NULL array", function);
    for (size_t i = 0; i < nvr; i++) {
        const VarInfo *v = find(vr[i]);
        if (!v || v->type != type || !v->set_mask)
            return fmu_fail(inst, "%s: value reference %u is not a settable %s", function, (unsigned)vr[i],
                            TYPE_NAMES[type]);
        if (!(inst->state & v->set_mask))
            return fmu_fail(inst, "%s: parameter %s (value reference %u) is fixed after initialization", function,
                            v->name, (unsigned)vr[i]);
        if (v->causality == VC_INPUT) {
            inst->u = ((const fmi2Real *)value)[i];
            inst->u_out = inst->u;
        } else {
            if (type == VT_REAL)
                *vars_real_parameter(&inst->mc.m.p, v) = ((const fmi2Real *)value)[i];
            else
                *vars_integer_parameter(&inst->mc.m.p, v) = ((const fmi2Integer *)value)[i];
            /* What the model derives follows every change, so that outputs
             * never mix old and new parameters (and a restored copy, which
             * derives them afresh, shows the same). */
            model_prepare(&inst->mc.m);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    return set_values(c, __func__, VT_REAL, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    return set_values(c, __func__, VT_INTEGER, vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    return set_values(c, __func__, VT_BOOLEAN, vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    CHECK(c, ST_INSTANTIATED | ST_INIT | ST_STEP);
    (void)value;
    if (nvr > 0)
        return fmu_fail(inst, "fmi2SetString: the FMU has no String variables (value reference %u)",
                        vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}
