/* Runs the SeatSuspension FMI 3.0 FMU's shared library (.so or .dll) through
 * the raw FMI 3.0 Co-Simulation API and prints every output after every step
 * with exact bits, so that one case run natively and, cross-compiled, under
 * wine or qemu can be compared to the last bit (tests/c/test_fmi3_platforms.py,
 * tests/c/test_fmi3_aarch64.py).
 *
 *   fmi3_run LIBRARY CASE [run]
 *       every step from the start; prints "step k: %a %a ..." per step
 *   fmi3_run LIBRARY CASE save K STATEFILE
 *       as run, and after step K writes the serialized FMU state to STATEFILE
 *   fmi3_run LIBRARY CASE restore K STATEFILE
 *       initialises, deserializes STATEFILE into the instance, and continues
 *       from step K + 1 (printing the steps as run would)
 *
 * CASE is the case file of tests/c/platform/fmu_run.c (written by
 * tests/c/test_platforms.py::write_case): every double as the 16 hex digits of
 * its IEEE-754 bits; "guid" is the instantiation token. The input is held
 * over each step. Exit code 0 only if every FMI call returned fmi3OK. */
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf (%a) on Windows, not msvcrt's */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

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

static void fail(const char *what)
{
    fprintf(stderr, "fmi3_run: %s\n", what);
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

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    fprintf(stderr, "%s (status %d): %s\n", category, (int)status, message);
}

static void check(fmi3Status status, const char *call)
{
    if (status != fmi3OK) {
        fprintf(stderr, "fmi3_run: %s returned status %d\n", call, (int)status);
        exit(1);
    }
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)(uintptr_t)symbol(lib, #name); if (!name) fail("missing " #name)

int main(int argc, char **argv)
{
    const char *mode = argc > 3 ? argv[3] : "run";
    if (argc < 3 || argc > 6 || (strcmp(mode, "run") == 0 ? argc > 4
                                 : (strcmp(mode, "save") != 0 && strcmp(mode, "restore") != 0) || argc != 6)) {
        fprintf(stderr, "usage: fmi3_run LIBRARY CASE [run] | save K STATEFILE | restore K STATEFILE\n");
        return 2;
    }
    const size_t k_state = argc == 6 ? (size_t)strtoul(argv[4], NULL, 10) : 0;
    static char token[128];
    static fmi3ValueReference real_vr[MAX_ITEMS], int_vr[MAX_ITEMS], out_vr[MAX_ITEMS], input_vr;
    static fmi3Float64 real_value[MAX_ITEMS], input[MAX_STEPS], out[MAX_ITEMS];
    static fmi3Int32 int_value[MAX_ITEMS];
    size_t n_real = 0, n_int = 0, n_out = 0, n_steps = 0;
    double dt = 0.0;
    FILE *f = fopen(argv[2], "r");
    if (!f) fail("cannot open the case file");
    char word[64], a[64], b[64];
    while (fscanf(f, "%63s", word) == 1) {
        if (strcmp(word, "guid") == 0 && fscanf(f, "%127s", token) == 1) continue;
        if (strcmp(word, "dt") == 0 && fscanf(f, "%63s", a) == 1) {
            dt = from_bits(a);
        } else if (strcmp(word, "real") == 0 && fscanf(f, "%63s %63s", a, b) == 2 && n_real < MAX_ITEMS) {
            real_vr[n_real] = (fmi3ValueReference)strtoul(a, NULL, 10);
            real_value[n_real++] = from_bits(b);
        } else if (strcmp(word, "integer") == 0 && fscanf(f, "%63s %63s", a, b) == 2 && n_int < MAX_ITEMS) {
            int_vr[n_int] = (fmi3ValueReference)strtoul(a, NULL, 10);
            int_value[n_int++] = (fmi3Int32)strtol(b, NULL, 10);
        } else if (strcmp(word, "output") == 0 && fscanf(f, "%63s", a) == 1 && n_out < MAX_ITEMS) {
            out_vr[n_out++] = (fmi3ValueReference)strtoul(a, NULL, 10);
        } else if (strcmp(word, "input") == 0 && fscanf(f, "%63s", a) == 1) {
            input_vr = (fmi3ValueReference)strtoul(a, NULL, 10);
            while (n_steps < MAX_STEPS && fscanf(f, "%63s", a) == 1) input[n_steps++] = from_bits(a);
        } else {
            fail("malformed case file");
        }
    }
    fclose(f);
    if (!token[0] || dt <= 0 || !n_out || !n_steps) fail("the case file lacks guid, dt, output or input");

    void *lib = open_library(argv[1]);
    if (!lib) fail("cannot load the library");
    LOAD(fmi3InstantiateCoSimulation); LOAD(fmi3EnterInitializationMode); LOAD(fmi3ExitInitializationMode);
    LOAD(fmi3SetFloat64); LOAD(fmi3SetInt32); LOAD(fmi3GetFloat64); LOAD(fmi3DoStep); LOAD(fmi3Terminate);
    LOAD(fmi3FreeInstance); LOAD(fmi3GetFMUState); LOAD(fmi3SetFMUState); LOAD(fmi3FreeFMUState);
    LOAD(fmi3SerializedFMUStateSize); LOAD(fmi3SerializeFMUState); LOAD(fmi3DeserializeFMUState);
    fmi3Instance fmu = fmi3InstantiateCoSimulation("platform", token, NULL, fmi3False, fmi3False, fmi3False,
                                                   fmi3False, NULL, 0, NULL, logger, NULL);
    if (!fmu) fail("fmi3InstantiateCoSimulation failed");
    check(fmi3SetFloat64(fmu, real_vr, n_real, real_value, n_real), "fmi3SetFloat64");
    check(fmi3SetInt32(fmu, int_vr, n_int, int_value, n_int), "fmi3SetInt32");
    check(fmi3EnterInitializationMode(fmu, fmi3False, 0.0, 0.0, fmi3False, 0.0), "fmi3EnterInitializationMode");
    check(fmi3ExitInitializationMode(fmu), "fmi3ExitInitializationMode");
    size_t first = 0;
    if (strcmp(mode, "restore") == 0) {
        FILE *sf = fopen(argv[5], "rb");
        if (!sf) fail("cannot open the state file");
        static fmi3Byte blob[1 << 16];
        const size_t n = fread(blob, 1, sizeof blob, sf);
        fclose(sf);
        fmi3FMUState state = NULL;
        check(fmi3DeserializeFMUState(fmu, blob, n, &state), "fmi3DeserializeFMUState");
        check(fmi3SetFMUState(fmu, state), "fmi3SetFMUState");
        check(fmi3FreeFMUState(fmu, &state), "fmi3FreeFMUState");
        first = k_state + 1;
    }
    for (size_t k = first; k < n_steps; k++) {
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        check(fmi3SetFloat64(fmu, &input_vr, 1, &input[k], 1), "fmi3SetFloat64(input)");
        check(fmi3DoStep(fmu, (double)k * dt, dt, fmi3True, &event, &terminate, &early, &last), "fmi3DoStep");
        check(fmi3GetFloat64(fmu, out_vr, n_out, out, n_out), "fmi3GetFloat64");
        printf("step %lu:", (unsigned long)k);
        for (size_t j = 0; j < n_out; j++) printf(" %a", out[j]);
        printf("\n");
        if (strcmp(mode, "save") == 0 && k == k_state) {
            fmi3FMUState state = NULL;
            size_t size = 0;
            check(fmi3GetFMUState(fmu, &state), "fmi3GetFMUState");
            check(fmi3SerializedFMUStateSize(fmu, state, &size), "fmi3SerializedFMUStateSize");
            fmi3Byte *blob = (fmi3Byte *)malloc(size);
            if (!blob) fail("out of memory");
            check(fmi3SerializeFMUState(fmu, state, blob, size), "fmi3SerializeFMUState");
            FILE *sf = fopen(argv[5], "wb");
            if (!sf || fwrite(blob, 1, size, sf) != size || fclose(sf) != 0) fail("cannot write the state file");
            printf("state after step %lu: %lu bytes\n", (unsigned long)k, (unsigned long)size);
            free(blob);
            check(fmi3FreeFMUState(fmu, &state), "fmi3FreeFMUState");
        }
    }
    check(fmi3Terminate(fmu), "fmi3Terminate");
    fmi3FreeInstance(fmu);
    return 0;
}
