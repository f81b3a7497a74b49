/* Runs the SeatSuspension FMU's shared library (.so or .dll) through the raw
 * FMI 2.0 Co-Simulation API and prints every output after every step with
 * exact bits, so that one case run on two platforms (natively, and
 * cross-compiled under wine) can be compared to the last bit.
 *
 *   fmu_run LIBRARY CASE run
 *       every step from the start; prints "step k: %a %a ..." per step
 *   fmu_run LIBRARY CASE save K STATEFILE
 *       as run, and after step K writes the serialized FMU state to STATEFILE
 *   fmu_run LIBRARY CASE restore K STATEFILE
 *       initialises, deserializes STATEFILE into the instance, and continues
 *       from step K + 1 (printing the steps as run would)
 *
 * CASE is a text file written by tests/c/test_platforms.py, every double as the
 * 16 hex digits of its IEEE-754 bits (so that no decimal conversion of any C
 * library can change a value):
 *   guid GUID
 *   dt BITS
 *   real VR BITS       (a Real parameter)
 *   integer VR VALUE   (an Integer parameter)
 *   output VR          (a Real output to print, in this order)
 *   input VR BITS...   (the input's value reference, then its value for each step)
 *
 * Exit code 0 only if every FMI call returned fmi2OK. */
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf (%a) on Windows, not msvcrt's */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifdef _WIN32
#include <windows.h>
static void *open_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *symbol(void *lib, const char *name) { return (void *)(uintptr_t)GetProcAddress((HMODULE)lib, name); }
#else
#include <dlfcn.h>
static void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *lib, const char *name) { return dlsym(lib, name); }
#endif

#define MAX_ITEMS 256
#define MAX_STEPS 100000

typedef struct {
    char guid[128];
    double dt;
    int n_real, n_int, n_out, n_steps;
    fmi2ValueReference real_vr[MAX_ITEMS], int_vr[MAX_ITEMS], out_vr[MAX_ITEMS], input_vr;
    fmi2Real real_value[MAX_ITEMS];
    fmi2Integer int_value[MAX_ITEMS];
    double *input;
} Case;

static void fail(const char *what)
{
    fprintf(stderr, "fmu_run: %s\n", what);
    exit(2);
}

static double from_bits(const char *hex)
{
    char *end;
    const uint64_t bits = (uint64_t)strtoull(hex, &end, 16);
    if (*end || strlen(hex) != 16) fail("a double in the case file is not 16 hex digits");
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

static void read_case(const char *path, Case *c)
{
    FILE *f = fopen(path, "r");
    if (!f) fail("cannot open the case file");
    memset(c, 0, sizeof *c);
    c->input = (double *)malloc(MAX_STEPS * sizeof(double));
    if (!c->input) fail("out of memory");
    char word[64], a[64], b[64];
    while (fscanf(f, "%63s", word) == 1) {
        if (strcmp(word, "guid") == 0 && fscanf(f, "%127s", c->guid) == 1) continue;
        if (strcmp(word, "dt") == 0 && fscanf(f, "%63s", a) == 1) {
            c->dt = from_bits(a);
        } else if (strcmp(word, "real") == 0 && fscanf(f, "%63s %63s", a, b) == 2 && c->n_real < MAX_ITEMS) {
            c->real_vr[c->n_real] = (fmi2ValueReference)strtoul(a, NULL, 10);
            c->real_value[c->n_real++] = from_bits(b);
        } else if (strcmp(word, "integer") == 0 && fscanf(f, "%63s %63s", a, b) == 2 && c->n_int < MAX_ITEMS) {
            c->int_vr[c->n_int] = (fmi2ValueReference)strtoul(a, NULL, 10);
            c->int_value[c->n_int++] = (fmi2Integer)strtol(b, NULL, 10);
        } else if (strcmp(word, "output") == 0 && fscanf(f, "%63s", a) == 1 && c->n_out < MAX_ITEMS) {
            c->out_vr[c->n_out++] = (fmi2ValueReference)strtoul(a, NULL, 10);
        } else if (strcmp(word, "input") == 0 && fscanf(f, "%63s", a) == 1) {
            c->input_vr = (fmi2ValueReference)strtoul(a, NULL, 10);
            while (c->n_steps < MAX_STEPS && fscanf(f, "%63s", a) == 1) c->input[c->n_steps++] = from_bits(a);
        } else {
            fail("malformed case file");
        }
    }
    fclose(f);
    if (!c->guid[0] || c->dt <= 0 || !c->n_out || !c->n_steps) fail("the case file lacks guid, dt, output or input");
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s] %s (status %d): %s\n", name, category, (int)status, message);
}

static void check(fmi2Status status, const char *call)
{
    if (status != fmi2OK) {
        fprintf(stderr, "fmu_run: %s returned status %d\n", call, (int)status);
        exit(1);
    }
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)(uintptr_t)symbol(lib, #name); if (!name) fail("missing " #name)

int main(int argc, char **argv)
{
    if (argc < 4 || (strcmp(argv[3], "run") != 0 && argc != 6)) {
        fprintf(stderr, "usage: fmu_run LIBRARY CASE run | save K STATEFILE | restore K STATEFILE\n");
        return 2;
    }
    const char *mode = argv[3];
    const int k_state = argc == 6 ? atoi(argv[4]) : -1;
    static Case c;
    read_case(argv[2], &c);
    void *lib = open_library(argv[1]);
    if (!lib) {
#ifndef _WIN32
        fprintf(stderr, "fmu_run: %s\n", dlerror());
#endif
        fail("cannot load the library");
    }
    LOAD(fmi2Instantiate); LOAD(fmi2SetupExperiment); LOAD(fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationMode); LOAD(fmi2SetReal); LOAD(fmi2SetInteger); LOAD(fmi2GetReal);
    LOAD(fmi2DoStep); LOAD(fmi2GetFMUstate); LOAD(fmi2SetFMUstate); LOAD(fmi2FreeFMUstate);
    LOAD(fmi2SerializedFMUstateSize); LOAD(fmi2SerializeFMUstate); LOAD(fmi2DeSerializeFMUstate);
    LOAD(fmi2Terminate); LOAD(fmi2FreeInstance);

    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component fmu = fmi2Instantiate("platform", fmi2CoSimulation, c.guid, "", &cb, fmi2False, fmi2False);
    if (!fmu) fail("fmi2Instantiate failed");
    check(fmi2SetupExperiment(fmu, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    check(fmi2SetReal(fmu, c.real_vr, (size_t)c.n_real, c.real_value), "fmi2SetReal");
    check(fmi2SetInteger(fmu, c.int_vr, (size_t)c.n_int, c.int_value), "fmi2SetInteger");
    check(fmi2EnterInitializationMode(fmu), "fmi2EnterInitializationMode");
    check(fmi2ExitInitializationMode(fmu), "fmi2ExitInitializationMode");

    int first = 0;
    if (strcmp(mode, "restore") == 0) {
        FILE *f = fopen(argv[5], "rb");
        if (!f) fail("cannot open the state file");
        static fmi2Byte blob[1 << 16];
        const size_t n = fread(blob, 1, sizeof blob, f);
        fclose(f);
        fmi2FMUstate state = NULL;
        check(fmi2DeSerializeFMUstate(fmu, blob, n, &state), "fmi2DeSerializeFMUstate");
        check(fmi2SetFMUstate(fmu, state), "fmi2SetFMUstate");
        check(fmi2FreeFMUstate(fmu, &state), "fmi2FreeFMUstate");
        first = k_state + 1;
    }
    fmi2Real out[MAX_ITEMS];
    for (int k = first; k < c.n_steps; k++) {
        /* time as the importer counts it: the k-th communication point */
        check(fmi2SetReal(fmu, &c.input_vr, 1, &c.input[k]), "fmi2SetReal(input)");
        check(fmi2DoStep(fmu, k * c.dt, c.dt, fmi2True), "fmi2DoStep");
        check(fmi2GetReal(fmu, c.out_vr, (size_t)c.n_out, out), "fmi2GetReal");
        printf("step %d:", k);
        for (int j = 0; j < c.n_out; j++) printf(" %a", out[j]);
        printf("\n");
        if (strcmp(mode, "save") == 0 && k == k_state) {
            fmi2FMUstate state = NULL;
            size_t size = 0;
            check(fmi2GetFMUstate(fmu, &state), "fmi2GetFMUstate");
            check(fmi2SerializedFMUstateSize(fmu, state, &size), "fmi2SerializedFMUstateSize");
            fmi2Byte *blob = (fmi2Byte *)malloc(size);
            if (!blob) fail("out of memory");
            check(fmi2SerializeFMUstate(fmu, state, blob, size), "fmi2SerializeFMUstate");
            FILE *f = fopen(argv[5], "wb");
            if (!f || fwrite(blob, 1, size, f) != size || fclose(f) != 0) fail("cannot write the state file");
            printf("state after step %d: %lu bytes\n", k, (unsigned long)size);
            free(blob);
            check(fmi2FreeFMUstate(fmu, &state), "fmi2FreeFMUstate");
        }
    }
    check(fmi2Terminate(fmu), "fmi2Terminate");
    fmi2FreeInstance(fmu);
    free(c.input);
    return 0;
}
