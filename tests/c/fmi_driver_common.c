/* The C driver's shared parts: loading the API, reporting, the importer's
 * callbacks, instances, the outputs, and the reference run. */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi_driver.h"

/* ---- the API ------------------------------------------------------------- */

Api api;
static void *lib_handle;

int load_api(const char *path)
{
    lib_handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib_handle) {
        fprintf(stdout, "FAIL  load: dlopen(%s): %s\n", path, dlerror());
        return 0;
    }
    int missing = 0;
#define X(name, fmi_mask, fmu_mask)                                                 \
    {                                                                               \
        void *sym = dlsym(lib_handle, "fmi2" #name);                                \
        if (!sym) {                                                                 \
            fprintf(stdout, "FAIL  load: fmi2" #name " is not exported\n");         \
            missing++;                                                              \
        }                                                                           \
        memcpy(&api.name, &sym, sizeof sym); /* object to function pointer */      \
    }
    FMI2_FUNCTIONS(X)
#undef X
    return missing == 0;
}

void unload_api(void)
{
    if (lib_handle) dlclose(lib_handle);
    lib_handle = NULL;
}

/* ---- the FMI state table --------------------------------------------------- */

const char *const STATE_NAMES[FMI2_N_STATES] = {
#define X(name) name,
    FMI2_STATES(X)
#undef X
};

const Fmi2Function FMI2_TABLE[] = {
#define X(name, fmi_mask, fmu_mask) {"fmi2" #name, fmi_mask, fmu_mask},
    FMI2_FUNCTIONS(X)
#undef X
};
const int N_FMI2_FUNCTIONS = (int)(sizeof FMI2_TABLE / sizeof FMI2_TABLE[0]);

const Fmi2Function *fmi2_function(const char *name)
{
    for (int k = 0; k < N_FMI2_FUNCTIONS; k++)
        if (strcmp(FMI2_TABLE[k].name, name) == 0) return &FMI2_TABLE[k];
    return NULL;
}

/* ---- checks and reporting ---------------------------------------------- */

const char *g_scenario = "";
int g_failed_checks;
int g_quick;
int g_verbose;

void check_failed(const char *file, int line, const char *fmt, ...)
{
    g_failed_checks++;
    if (g_failed_checks > 25) return; /* the first ones tell the story */
    const char *base = strrchr(file, '/');
    va_list ap;
    va_start(ap, fmt);
    fprintf(stdout, "    check failed [%s, %s:%d]: ", g_scenario, base ? base + 1 : file, line);
    vfprintf(stdout, fmt, ap);
    fprintf(stdout, "\n");
    va_end(ap);
    fflush(stdout);
}

void info(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stdout, "    info [%s]: ", g_scenario);
    vfprintf(stdout, fmt, ap);
    fprintf(stdout, "\n");
    va_end(ap);
    fflush(stdout);
}

const char *status_name(fmi2Status s)
{
    static const char *const names[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal",
                                        "fmi2Pending"};
    return (int)s >= 0 && (int)s < 6 ? names[s] : "(invalid status)";
}

double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the importer's callbacks ------------------------------------------- */

LogStats g_log_orphan;

void log_stats_init(LogStats *ls, const char *expect_name)
{
    memset(ls, 0, sizeof *ls);
    pthread_mutex_init(&ls->lock, NULL);
    ls->expect_name = expect_name;
}

static int is_declared_category(const char *category)
{
    static const char *const declared[MD_N_LOG_CATEGORIES] = {
#define X(name) name,
        MD_LOG_CATEGORIES(X)
#undef X
    };
    if (!category) return 0;
    for (int i = 0; i < MD_N_LOG_CATEGORIES; i++)
        if (strcmp(category, declared[i]) == 0) return 1;
    return 0;
}

/* The message is a printf format (FMI 2.0, 2.1.5): format it with the
 * variadic arguments, as every importer must. */
void logger(fmi2ComponentEnvironment env, fmi2String instanceName, fmi2Status status, fmi2String category,
            fmi2String message, ...)
{
    LogStats *ls = env ? (LogStats *)env : &g_log_orphan;
    char text[1024];
    text[0] = '\0';
    if (message) {
        va_list ap;
        va_start(ap, message);
        vsnprintf(text, sizeof text, message, ap);
        va_end(ap);
    }
    pthread_mutex_lock(&ls->lock);
    if ((int)status >= 0 && (int)status < 6)
        ls->count[status]++;
    else
        ls->bad_status++;
    if (text[0] == '\0') ls->empty++;
    if (!is_declared_category(category)) ls->bad_category++;
    if (!instanceName || (ls->expect_name && strcmp(instanceName, ls->expect_name) != 0)) ls->bad_name++;
    if (status == fmi2Error && (!category || strcmp(category, "logStatusError") != 0))
        ls->error_not_in_error_category++;
    memcpy(ls->last, text, sizeof text);
    if (status == fmi2Error) memcpy(ls->last_error, text, sizeof text);
    pthread_mutex_unlock(&ls->lock);
    if (g_verbose)
        fprintf(stdout, "      log %s [%s] %s: %s\n", instanceName ? instanceName : "(null)",
                category ? category : "(null)", status_name(status), text);
}

static pthread_mutex_t g_alloc_lock = PTHREAD_MUTEX_INITIALIZER;
static long g_live_blocks;
static long g_fail_countdown = -1;

void fail_allocation_after(long n)
{
    pthread_mutex_lock(&g_alloc_lock);
    g_fail_countdown = n;
    pthread_mutex_unlock(&g_alloc_lock);
}

void *cb_allocate(size_t nobj, size_t size)
{
    pthread_mutex_lock(&g_alloc_lock);
    int fail = 0;
    if (g_fail_countdown == 0)
        fail = 1;
    else if (g_fail_countdown > 0)
        g_fail_countdown--;
    void *p = fail ? NULL : calloc(nobj, size);
    if (p) g_live_blocks++;
    pthread_mutex_unlock(&g_alloc_lock);
    return p;
}

void cb_free(void *p)
{
    if (!p) return;
    pthread_mutex_lock(&g_alloc_lock);
    g_live_blocks--;
    pthread_mutex_unlock(&g_alloc_lock);
    free(p);
}

long live_blocks(void)
{
    pthread_mutex_lock(&g_alloc_lock);
    const long n = g_live_blocks;
    pthread_mutex_unlock(&g_alloc_lock);
    return n;
}

/* ---- one instance as the importer holds it ------------------------------- */

const char *g_resource_uri = "file:///nonexistent/resources";

int inst_new(Inst *in, const char *name, fmi2Boolean logging)
{
    memset(in, 0, sizeof *in);
    snprintf(in->name, sizeof in->name, "%s", name);
    log_stats_init(&in->log, in->name);
    in->cb.logger = logger;
    in->cb.allocateMemory = cb_allocate;
    in->cb.freeMemory = cb_free;
    in->cb.stepFinished = NULL;
    in->cb.componentEnvironment = &in->log;
    in->c = api.Instantiate(in->name, fmi2CoSimulation, MD_GUID, g_resource_uri, &in->cb, fmi2False, logging);
    return in->c != NULL;
}

void inst_free(Inst *in)
{
    if (in->c) api.FreeInstance(in->c);
    in->c = NULL;
    pthread_mutex_destroy(&in->log.lock);
}

void check_log_hygiene(const Inst *in)
{
    const LogStats *l = &in->log;
    EXPECT(l->empty == 0, "%s: %d logged messages are empty", in->name, l->empty);
    EXPECT(l->bad_category == 0, "%s: %d messages in undeclared log categories", in->name, l->bad_category);
    EXPECT(l->bad_name == 0, "%s: %d messages with a wrong instance name", in->name, l->bad_name);
    EXPECT(l->bad_status == 0, "%s: %d messages with an invalid status", in->name, l->bad_status);
    EXPECT(l->error_not_in_error_category == 0, "%s: %d fmi2Error messages outside logStatusError", in->name,
           l->error_not_in_error_category);
}

/* ---- the model's outputs -------------------------------------------------- */

const Output OUTPUTS[N_OUT] = {
#define X(name, vr, type, feedthrough) {name, vr, type, feedthrough},
    MD_OUTPUTS(X)
#undef X
};

/* The outputs by type, for one getter call each; where[] is each one's place in OUTPUTS. */
static fmi2ValueReference g_vr[3][N_OUT];
static int g_where[3][N_OUT], g_n[3];

void init_outputs(void)
{
    memset(g_n, 0, sizeof g_n);
    for (int k = 0; k < N_OUT; k++) {
        const int t = OUTPUTS[k].type == 'R' ? 0 : OUTPUTS[k].type == 'I' ? 1 : 2;
        g_vr[t][g_n[t]] = OUTPUTS[k].vr;
        g_where[t][g_n[t]++] = k;
    }
}

int output_index(const char *name)
{
    for (int k = 0; k < N_OUT; k++)
        if (strcmp(OUTPUTS[k].name, name) == 0) return k;
    return -1;
}

fmi2Status read_outputs(fmi2Component c, double *out)
{
    fmi2Real r[N_OUT];
    fmi2Integer i[N_OUT];
    fmi2Boolean b[N_OUT];
    fmi2Status worst = fmi2OK, s;
    if (g_n[0]) {
        s = api.GetReal(c, g_vr[0], (size_t)g_n[0], r);
        if (s > worst) worst = s;
    }
    if (g_n[1]) {
        s = api.GetInteger(c, g_vr[1], (size_t)g_n[1], i);
        if (s > worst) worst = s;
    }
    if (g_n[2]) {
        s = api.GetBoolean(c, g_vr[2], (size_t)g_n[2], b);
        if (s > worst) worst = s;
    }
    for (int k = 0; k < g_n[0]; k++) out[g_where[0][k]] = r[k];
    for (int k = 0; k < g_n[1]; k++) out[g_where[1][k]] = i[k];
    for (int k = 0; k < g_n[2]; k++) out[g_where[2][k]] = b[k];
    return worst;
}

int all_finite(const double *v, int n)
{
    for (int k = 0; k < n; k++)
        if (!isfinite(v[k])) return 0;
    return 1;
}

/* ---- setting values, reaching states ---------------------------------------- */

const fmi2ValueReference VR_INPUT = VR_a_floor;

fmi2Status set_input(fmi2Component c, double a)
{
    const fmi2Real v = a;
    return api.SetReal(c, &VR_INPUT, 1, &v);
}

fmi2Status set_int(fmi2Component c, fmi2ValueReference vr, int value)
{
    const fmi2Integer v = value;
    return api.SetInteger(c, &vr, 1, &v);
}

fmi2Status set_real(fmi2Component c, fmi2ValueReference vr, double value)
{
    const fmi2Real v = value;
    return api.SetReal(c, &vr, 1, &v);
}

/* A body-model driver together with its frame mass (the FMU warns when a
 * body model sits on the rigid load's 56.2 kg). */
fmi2Status set_driver(fmi2Component c, int driver)
{
    const fmi2Status st = set_int(c, VR_driver, driver);
    if (st != fmi2OK || driver == 1) return st;
    return set_real(c, VR_m0, 14.62);
}

fmi2Status initialize(fmi2Component c, double t0)
{
    fmi2Status s = api.SetupExperiment(c, fmi2False, 0.0, t0, fmi2False, 0.0);
    if (s != fmi2OK) return s;
    s = api.EnterInitializationMode(c);
    if (s != fmi2OK) return s;
    return api.ExitInitializationMode(c);
}

/* stepComplete and terminated at t = 1e-3 s after one step; error from there
 * by a refused call. */
int bring_to(Inst *in, int state)
{
    if (state == ST_I) return 1;
    if (api.SetupExperiment(in->c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK) return 0;
    if (api.EnterInitializationMode(in->c) != fmi2OK) return 0;
    if (state == ST_N) return 1;
    /* A 1 g mass on a 1e9 N/m cushion: the explicit integrator's stable step
     * is set by that ~160 kHz mode, some 400 internal steps per ms, so the
     * first 1 ms step fits a budget of 2000 and a 1 s step does not. */
    if (state == ST_F && (set_real(in->c, VR_m0, 1e-3) != fmi2OK || set_real(in->c, VR_Kc, 1e9) != fmi2OK ||
                          set_int(in->c, VR_max_internal_steps, 2000) != fmi2OK))
        return 0;
    if (api.ExitInitializationMode(in->c) != fmi2OK) return 0;
    if (set_input(in->c, 1.0) != fmi2OK || api.DoStep(in->c, 0.0, STEP_FAILED_AT, fmi2True) != fmi2OK) return 0;
    if (state == ST_S) return 1;
    if (state == ST_F) return api.DoStep(in->c, STEP_FAILED_AT, 1.0, fmi2True) == fmi2Discard;
    if (state == ST_E) return api.ExitInitializationMode(in->c) == fmi2Error; /* any refused call */
    return api.Terminate(in->c) == fmi2OK;
}

void expect_discarded(Inst *in, double t_start, int discards0, const char *what)
{
    fmi2Real t_last = NAN;
    fmi2Status kind = fmi2OK;
    EXPECT(in->log.count[fmi2Discard] > discards0, "%s: fmi2Discard without a logged reason", what);
    EXPECT(api.GetRealStatus(in->c, fmi2LastSuccessfulTime, &t_last) == fmi2OK && t_last == t_start,
           "%s: fmi2LastSuccessfulTime = %.17g, expected the step's start %.17g", what, t_last, t_start);
    EXPECT(api.GetStatus(in->c, fmi2DoStepStatus, &kind) == fmi2OK && kind == fmi2Discard,
           "%s: fmi2GetStatus(fmi2DoStepStatus) does not answer fmi2Discard", what);
}

double sine_at(int k, double dt, double amp, double freq)
{
    return amp * sin(2.0 * 3.14159265358979323846 * freq * (double)k * dt);
}

int run_sine(fmi2Component c, int k0, int n, double dt, double amp, double freq, double *out)
{
    for (int k = k0; k < k0 + n; k++) {
        if (set_input(c, sine_at(k, dt, amp, freq)) != fmi2OK) return k - k0;
        if (api.DoStep(c, (double)k * dt, dt, fmi2True) != fmi2OK) return k - k0;
        if (out && read_outputs(c, out + (size_t)(k - k0) * N_OUT) != fmi2OK) return k - k0;
    }
    return n;
}

/* ---- the reference run -------------------------------------------------------- */

double g_ref[REF_STEPS * N_OUT];

int compute_reference(void)
{
    Inst in;
    if (!inst_new(&in, "reference", fmi2False)) return 0;
    int ok = initialize(in.c, 0.0) == fmi2OK &&
             run_sine(in.c, 0, REF_STEPS, REF_DT, REF_AMP, REF_FREQ, g_ref) == REF_STEPS &&
             all_finite(g_ref, REF_STEPS * N_OUT);
    inst_free(&in);
    return ok;
}

int matches_reference(fmi2Component c, const char *what)
{
    static double run[REF_STEPS * N_OUT];
    if (initialize(c, 0.0) != fmi2OK) {
        FAILED("%s: initialization failed", what);
        return 0;
    }
    const int n = run_sine(c, 0, REF_STEPS, REF_DT, REF_AMP, REF_FREQ, run);
    if (n != REF_STEPS) {
        FAILED("%s: only %d of %d steps went through", what, n, REF_STEPS);
        return 0;
    }
    if (memcmp(run, g_ref, sizeof run) != 0) {
        FAILED("%s: the run differs from a fresh instance's", what);
        return 0;
    }
    return 1;
}

/* ---- serialised FMU states ------------------------------------------------------ */

/* FNV-1a 64 over the blob, as the layout's trailer (the FMU's checksum). */
uint64_t fnv1a64(const unsigned char *p, size_t n)
{
    uint64_t h = 14695981039346656037ull; /* the FNV offset basis */
    for (size_t k = 0; k < n; k++) {
        h ^= p[k];
        h *= 1099511628211ull;
    }
    return h;
}

void put_le(unsigned char *p, uint64_t v, int nbytes)
{
    for (int k = 0; k < nbytes; k++) p[k] = (unsigned char)(v >> (8 * k));
}

uint32_t get_le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Re-seal an edited blob so that only the edit, not the checksum, can be
 * the reason it is refused. */
void reseal(unsigned char *blob, size_t n)
{
    put_le(blob + n - 8, fnv1a64(blob, n - 8), 8);
}

int seal_matches(const unsigned char *blob, size_t n)
{
    unsigned char tail[8];
    put_le(tail, fnv1a64(blob, n - 8), 8);
    return memcmp(tail, blob + n - 8, 8) == 0;
}


/* A Real (8 bytes) or Integer (4 bytes) field, little-endian as the FMU writes it. */
void put_field(unsigned char *blob, size_t offset, int is_int, double value)
{
    if (is_int) {
        put_le(blob + offset, (uint32_t)(int32_t)value, 4);
    } else {
        uint64_t bits;
        memcpy(&bits, &value, 8);
        put_le(blob + offset, bits, 8);
    }
}

/* Where a value sits in the serialised FMU state, whatever the layout: the
 * offset at which the blobs of two fresh instances, configured with a and
 * with b, hold exactly a and b (8 bytes for a Real, 4 for an Integer).
 * -1 if no such place or more than one. */
long locate_field(Configure configure, const void *arg, int is_int, double a, double b)
{
    unsigned char *blobs[2] = {NULL, NULL};
    size_t sizes[2] = {0, 0};
    const double values[2] = {a, b};
    for (int k = 0; k < 2; k++) {
        Inst in;
        if (!inst_new(&in, "locate", fmi2False)) return -1;
        configure(in.c, arg, values[k]);
        fmi2FMUstate fs = NULL;
        if (api.GetFMUstate(in.c, &fs) == fmi2OK &&
            api.SerializedFMUstateSize(in.c, fs, &sizes[k]) == fmi2OK && (blobs[k] = calloc(1, sizes[k])) != NULL)
            api.SerializeFMUstate(in.c, fs, (fmi2Byte *)blobs[k], sizes[k]);
        if (fs) api.FreeFMUstate(in.c, &fs);
        inst_free(&in);
    }
    long found = -1;
    int matches = 0;
    const size_t width = is_int ? 4 : 8;
    if (blobs[0] && blobs[1] && sizes[0] == sizes[1]) {
        unsigned char want[2][8];
        for (int k = 0; k < 2; k++) put_field(want[k], 0, is_int, values[k]);
        for (size_t o = 0; o + width + 8 <= sizes[0]; o++)
            if (memcmp(blobs[0] + o, want[0], width) == 0 && memcmp(blobs[1] + o, want[1], width) == 0)
                found = (long)o, matches++;
    }
    free(blobs[0]);
    free(blobs[1]);
    return matches == 1 ? found : -1;
}

typedef struct {
    fmi2ValueReference vr;
    int is_int;
} ParameterRef;

static void set_parameter(fmi2Component c, const void *arg, double value)
{
    const ParameterRef *p = arg;
    if (p->is_int)
        set_int(c, p->vr, (int)value);
    else
        set_real(c, p->vr, value);
}

long locate_parameter(fmi2ValueReference vr, int is_int, double a, double b)
{
    const ParameterRef p = {vr, is_int};
    return locate_field(set_parameter, &p, is_int, a, b);
}
