/* A C importer that drives the SeatSuspension FMU's shared library through
 * the raw FMI 2.0 Co-Simulation API, the way a simulation tool does, and
 * checks that it never crashes, hangs, leaks or answers wrongly:
 *
 *   normal      the usual call sequence, 2 s of sine input at 1 ms
 *   states      every function in every state, against the FMI state table
 *               (tests/fmi2_states.json): refused ones give fmi2Error with a
 *               logged message; fmi2Reset recovers to a fresh instance
 *   reset       fmi2Reset from every state reproduces a fresh run bit for bit
 *   nulls       NULL instances, NULL arrays with nvr > 0, bad instantiation
 *   inputs      NaN, infinite and huge inputs
 *   steps       communication steps from 1e-9 s to 10 s
 *   extremes    extreme but valid parameter values and tolerances
 *   fmustate    Get/Set/FreeFMUstate, serialisation, and refusal of truncated,
 *               bit-flipped, wrong-version and inconsistent blobs
 *   feedthrough only the outputs ModelStructure declares dependent on a_floor
 *               change when the input alone changes
 *   alloc       the importer's allocator failing
 *   many        200 instances alive at once, stepped interleaved
 *   threads     instances on several threads at once
 *
 * Files: fmi_driver.h and fmi_driver_common.c (shared parts), then one file
 * per group of scenarios: _lifecycle (normal, states, reset), _arguments
 * (nulls, inputs, steps, extremes), _fmustate, _feedthrough, _instances
 * (alloc, many, threads).
 *
 * Usage: fmi_driver PATH/TO/SeatSuspension.so [--quick] [scenario ...]
 *   --quick  fewer steps in the long loops (for valgrind); every check stays.
 * Environment: FMI_DRIVER_VERBOSE=1 prints every logged message;
 *              FMI_DRIVER_TIMEOUT=seconds per scenario (default 300).
 * Exit code 0 only if every scenario passed.
 *
 * Build: see the Makefile beside this file. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi_driver.h"

/* ---- watchdog: a hang is a failure, not a stuck CI run ------------------- */

static void on_alarm(int sig)
{
    (void)sig;
    static const char msg[] = "\nFAIL  watchdog: a scenario did not finish in time (hang?)\n";
    if (write(STDOUT_FILENO, msg, sizeof msg - 1) < 0) { /* nothing more to do */
    }
    _exit(3);
}

/* ---- main ------------------------------------------------------------------- */

typedef struct {
    const char *name;
    void (*run)(void);
} Scenario;

static const Scenario SCENARIOS[] = {
    {"normal", scenario_normal},     {"states", scenario_states},     {"nulls", scenario_nulls},
    {"reset", scenario_reset},       {"fmustate", scenario_fmustate}, {"feedthrough", scenario_feedthrough},
    {"inputs", scenario_inputs},     {"steps", scenario_steps},       {"extremes", scenario_extremes},
    {"alloc", scenario_alloc},       {"many", scenario_many},         {"threads", scenario_threads},
};
#define N_SCENARIOS ((int)(sizeof SCENARIOS / sizeof SCENARIOS[0]))

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (argc < 2) {
        fprintf(stderr, "usage: %s PATH/TO/SeatSuspension.so [--quick] [scenario ...]\n", argv[0]);
        return 2;
    }
    const char *path = argv[1];
    int selected[N_SCENARIOS] = {0}, any_selected = 0;
    for (int a = 2; a < argc; a++) {
        if (strcmp(argv[a], "--quick") == 0) {
            g_quick = 1;
            continue;
        }
        int found = 0;
        for (int k = 0; k < N_SCENARIOS; k++)
            if (strcmp(argv[a], SCENARIOS[k].name) == 0) selected[k] = found = any_selected = 1;
        if (!found) {
            fprintf(stderr, "unknown scenario %s\n", argv[a]);
            return 2;
        }
    }
    const char *v = getenv("FMI_DRIVER_VERBOSE");
    g_verbose = v && v[0] && strcmp(v, "0") != 0;
    const char *to = getenv("FMI_DRIVER_TIMEOUT");
    const unsigned timeout = to && atoi(to) > 0 ? (unsigned)atoi(to) : 300u;
    signal(SIGALRM, on_alarm);
    log_stats_init(&g_log_orphan, NULL);
    init_outputs();

    if (!load_api(path)) return 1;
    if (!compute_reference()) {
        fprintf(stdout, "FAIL  reference: the basic run does not work\n");
        return 1;
    }
    int passed = 0, failed = 0;
    const double t_all = now_seconds();
    for (int k = 0; k < N_SCENARIOS; k++) {
        if (any_selected && !selected[k]) continue;
        g_scenario = SCENARIOS[k].name;
        g_failed_checks = 0;
        const double t0 = now_seconds();
        alarm(timeout);
        SCENARIOS[k].run();
        alarm(0);
        const int orphan = g_log_orphan.count[fmi2Error] + g_log_orphan.count[fmi2OK] + g_log_orphan.count[fmi2Warning];
        if (orphan) {
            FAILED("%d messages were logged without the componentEnvironment", orphan);
            memset(g_log_orphan.count, 0, sizeof g_log_orphan.count);
        }
        if (g_failed_checks == 0) {
            passed++;
            fprintf(stdout, "PASS  %-11s (%.2f s)\n", g_scenario, now_seconds() - t0);
        } else {
            failed++;
            fprintf(stdout, "FAIL  %-11s (%d checks failed, %.2f s)\n", g_scenario, g_failed_checks,
                    now_seconds() - t0);
        }
    }
    if (live_blocks() != 0) {
        fprintf(stdout, "FAIL  callbacks: %ld blocks allocated through allocateMemory were never freed\n",
                live_blocks());
        failed++;
    }
    pthread_mutex_destroy(&g_log_orphan.lock);
    unload_api();
    fprintf(stdout, "fmi_driver: %d scenarios passed, %d failed (%.2f s)\n", passed, failed, now_seconds() - t_all);
    return failed ? 1 : 0;
}
