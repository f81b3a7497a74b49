/* Variable access over the table that build_fmu.py generates from
 * modelDescription.xml (variable_table.h): fmi2Get/Set are loops over it,
 * the XML's min/max are checked from it, the FMU state serialises the
 * parameters through it. */
#ifndef SEAT_FMU_VARS_H
#define SEAT_FMU_VARS_H

#include <stddef.h>

#include "fmu_instance.h"
#include "parameters.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

enum { VC_PARAMETER, VC_CALCULATEDPARAMETER, VC_INPUT, VC_OUTPUT, VC_LOCAL, VC_INDEPENDENT };
enum { VV_CONSTANT, VV_FIXED, VV_TUNABLE, VV_DISCRETE, VV_CONTINUOUS };

typedef struct {
    unsigned vr;
    const char *name, *unit;
    int type;        /* VT_* */
    int causality;   /* VC_* */
    int variability; /* VV_* */
    /* Where the value lives: a parameter at this offset in ModelParams, an
     * output or calculated parameter in ModelOutputs; the input in the
     * instance. */
    size_t offset;
    int set_mask; /* FMI states (ST_*) in which fmi2Set may change it; 0 = never */
    int has_min, has_max;
    double min, max;
    const char *codes; /* "1 (rigid), 2 (one_dof), ..." of a coded Integer, else NULL */
} VarInfo;

/* The row of a value reference; NULL where there is none. */
const VarInfo *vars_find(unsigned int vr);
size_t vars_count(void);
const VarInfo *vars_row(size_t i);
double *vars_real_parameter(ModelParams *p, const VarInfo *v);
int *vars_integer_parameter(ModelParams *p, const VarInfo *v);

/* Every parameter finite and within the model description's min/max;
 * otherwise nonzero, and msg names the parameter and its value. */
int vars_check_parameters(const ModelParams *p, char *msg, size_t len);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
