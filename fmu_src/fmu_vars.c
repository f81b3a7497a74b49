/* The variable table generated from modelDescription.xml: lookups by value
 * reference and row, where a parameter lives, the table's min/max checks.
 * Pure functions of the table: no instance, no logging (fmu_values.c gets
 * and sets an instance's variables through them). */
#include <math.h>
#include <stdio.h>
#include <string.h>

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

const VarInfo *vars_find(unsigned int vr)
{
    if (vr > MAX_VALUE_REFERENCE || VARIABLE_ROW[vr] < 0) return NULL;
    return &VARIABLES[VARIABLE_ROW[vr]];
}

int fmu_is_output(unsigned int vr)
{
    const VarInfo *v = vars_find(vr);
    return v && v->causality == VC_OUTPUT;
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
