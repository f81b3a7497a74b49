/* Instances: the importer's allocator failing, 200 instances at once,
 * instances on several threads. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_driver.h"

/* ---- scenario: the importer's allocator fails ----------------------------- */

void scenario_alloc(void)
{
    const long blocks0 = live_blocks();
    for (long fail_at = 0; fail_at < 4; fail_at++) {
        LogStats ls;
        log_stats_init(&ls, "alloc");
        fmi2CallbackFunctions cb = {logger, cb_allocate, cb_free, NULL, &ls};
        fail_allocation_after(fail_at);
        fmi2Component c = api.Instantiate("alloc", fmi2CoSimulation, MD_GUID, NULL, &cb, fmi2False, fmi2False);
        fail_allocation_after(-1);
        if (c == NULL) {
            EXPECT(ls.count[fmi2Error] > 0, "failed allocation %ld: NULL without a logged error", fail_at);
        } else {
            /* instantiation needed fewer blocks: fail the FMU-state allocation */
            EXPECT_OK(initialize(c, 0.0), "initialize");
            fmi2FMUstate fs = NULL;
            fail_allocation_after(0);
            const fmi2Status st = api.GetFMUstate(c, &fs);
            fail_allocation_after(-1);
            EXPECT(st == fmi2Error && fs == NULL, "fmi2GetFMUstate with a failing allocator returned %s",
                   status_name(st));
            EXPECT(ls.count[fmi2Error] > 0, "no error logged for the failed allocation");
            EXPECT_OK(api.Reset(c), "fmi2Reset");
            EXPECT_OK(api.GetFMUstate(c, &fs), "fmi2GetFMUstate");
            api.FreeFMUstate(c, &fs);
            api.FreeInstance(c);
            break;
        }
        EXPECT(live_blocks() == blocks0, "failed instantiation %ld leaked %ld blocks", fail_at,
               live_blocks() - blocks0);
        pthread_mutex_destroy(&ls.lock);
    }
    EXPECT(live_blocks() == blocks0, "leaked %ld blocks", live_blocks() - blocks0);
}

/* ---- scenario: many instances at once ------------------------------------- */

#define N_MANY 200

static void many_params(fmi2Component c, int k)
{
    set_driver(c, 1 + k % 3);
    set_int(c, VR_damper_mount, 1 + (k / 3) % 2);
    set_real(c, VR_FCD, 5.0 + k % 7);
}

void scenario_many(void)
{
    const int nsteps = g_quick ? 40 : 400;
    const double dt = 1e-3;
    Inst *insts = calloc(N_MANY, sizeof(Inst));
    double *last = calloc((size_t)N_MANY * N_OUT, sizeof(double));
    if (!insts || !last) {
        FAILED("out of memory");
        free(insts), free(last);
        return;
    }
    const long blocks0 = live_blocks();
    int alive = 0;
    for (int k = 0; k < N_MANY; k++) {
        char name[32];
        snprintf(name, sizeof name, "seat%03d", k);
        if (!inst_new(&insts[k], name, fmi2False)) break;
        alive++;
        many_params(insts[k].c, k);
        if (initialize(insts[k].c, 0.0) != fmi2OK) FAILED("%s: initialization failed", name);
    }
    EXPECT(alive == N_MANY, "only %d of %d instances could be created", alive, N_MANY);
    int bad = 0;
    for (int s = 0; s < nsteps; s++) /* interleaved: one step of each in turn */
        for (int k = 0; k < alive; k++) {
            if (set_input(insts[k].c, sine_at(s, dt, 2.0 + 0.05 * k, 1.0 + 0.02 * k)) != fmi2OK) bad++;
            if (api.DoStep(insts[k].c, s * dt, dt, fmi2True) != fmi2OK) bad++;
        }
    EXPECT(bad == 0, "%d calls failed while stepping interleaved", bad);
    for (int k = 0; k < alive; k++) {
        EXPECT(read_outputs(insts[k].c, last + (size_t)k * N_OUT) == fmi2OK, "read outputs %d", k);
        EXPECT(all_finite(last + (size_t)k * N_OUT, N_OUT), "instance %d: outputs not finite", k);
    }
    /* Free in a scrambled order: odd ones first, then the even ones backwards. */
    for (int k = 1; k < alive; k += 2) {
        EXPECT_OK(api.Terminate(insts[k].c), "fmi2Terminate");
        check_log_hygiene(&insts[k]);
        inst_free(&insts[k]);
    }
    for (int k = (alive - 1) & ~1; k >= 0; k -= 2) {
        check_log_hygiene(&insts[k]);
        inst_free(&insts[k]);
    }
    EXPECT(live_blocks() == blocks0, "%ld blocks not freed after freeing all instances", live_blocks() - blocks0);
    /* No interference: a few of them alone give the same results. */
    const int probes[] = {0, 1, 2, 57, 123, N_MANY - 1};
    for (size_t p = 0; p < sizeof probes / sizeof probes[0]; p++) {
        const int k = probes[p];
        if (k >= alive) continue;
        Inst solo;
        if (!inst_new(&solo, "solo", fmi2False)) continue;
        many_params(solo.c, k);
        initialize(solo.c, 0.0);
        for (int s = 0; s < nsteps; s++) {
            set_input(solo.c, sine_at(s, dt, 2.0 + 0.05 * k, 1.0 + 0.02 * k));
            api.DoStep(solo.c, s * dt, dt, fmi2True);
        }
        double out[N_OUT];
        read_outputs(solo.c, out);
        EXPECT(memcmp(out, last + (size_t)k * N_OUT, sizeof out) == 0,
               "instance %d alone differs from it among %d others", k, alive);
        inst_free(&solo);
    }
    info("%d instances alive at once, %d interleaved steps each", alive, nsteps);
    free(insts);
    free(last);
}

/* ---- scenario: instances on several threads ------------------------------- */

#define N_THREADS 4

typedef struct {
    int id, ok;
    double out[REF_STEPS * N_OUT];
} ThreadJob;

static void *thread_main(void *arg)
{
    ThreadJob *job = (ThreadJob *)arg;
    Inst in;
    char name[32];
    snprintf(name, sizeof name, "thread%d", job->id);
    job->ok = 0;
    if (!inst_new(&in, name, fmi2False)) return NULL;
    for (int rep = 0; rep < 2; rep++) {
        if (initialize(in.c, 0.0) != fmi2OK) break;
        if (run_sine(in.c, 0, REF_STEPS, REF_DT, REF_AMP, REF_FREQ, job->out) != REF_STEPS) break;
        if (memcmp(job->out, g_ref, sizeof job->out) != 0) break;
        if (api.Reset(in.c) != fmi2OK) break;
        job->ok = rep + 1;
    }
    inst_free(&in);
    return NULL;
}

void scenario_threads(void)
{
    static ThreadJob jobs[N_THREADS];
    pthread_t tid[N_THREADS];
    int started = 0;
    for (int k = 0; k < N_THREADS; k++) {
        jobs[k].id = k;
        if (pthread_create(&tid[k], NULL, thread_main, &jobs[k]) != 0) break;
        started++;
    }
    for (int k = 0; k < started; k++) pthread_join(tid[k], NULL);
    EXPECT(started == N_THREADS, "only %d threads started", started);
    for (int k = 0; k < started; k++)
        EXPECT(jobs[k].ok == 2, "thread %d: run differs from the single-threaded reference (ok = %d)", k, jobs[k].ok);
}
