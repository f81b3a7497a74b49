/* FMU state: get, set, free, serialise, and refusal of damaged blobs. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_driver.h"

/* ---- scenario: FMU state and serialization -------------------------------- */

/* A deserialisation that must be refused; the instance is then in the
 * error state, which fmi2DeSerializeFMUstate is still allowed in. */
static void expect_refused(Inst *victim, const unsigned char *blob, size_t n, const char *what)
{
    fmi2FMUstate fs = NULL;
    EXPECT_ERROR(victim, api.DeSerializeFMUstate(victim->c, (const fmi2Byte *)blob, n, &fs), what);
    EXPECT(fs == NULL, "%s: a state was returned", what);
    if (fs) api.FreeFMUstate(victim->c, &fs);
}

/* A resealed edit must be refused for its content, not its checksum. */
static void expect_refused_sealed(Inst *victim, const unsigned char *blob, size_t n, const char *what)
{
    expect_refused(victim, blob, n, what);
    EXPECT(strstr(victim->log.last_error, "checksum") == NULL, "%s: refused only by the checksum: %s", what,
           victim->log.last_error);
}

static void set_stop_time(fmi2Component c, const void *arg, double stop)
{
    (void)arg;
    api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, stop);
}

void scenario_fmustate(void)
{
    const int n1 = 400, n2 = g_quick ? 300 : 800;
    const double dt = 1e-3, amp = 9.0, freq = 2.5;
    double *a = malloc(sizeof(double) * N_OUT * (size_t)n2), *b = malloc(sizeof(double) * N_OUT * (size_t)n2);
    Inst in, other, victim;
    if (!a || !b || !inst_new(&in, "fmustate", fmi2False) || !inst_new(&other, "fmustate-other", fmi2False) ||
        !inst_new(&victim, "fmustate-victim", fmi2False)) {
        FAILED("setup failed");
        free(a), free(b);
        return;
    }
    const long blocks0 = live_blocks();

    /* Get, continue, set, continue again: the same trajectory bit for bit. */
    EXPECT_OK(initialize(in.c, 0.0), "initialize");
    EXPECT(run_sine(in.c, 0, n1, dt, amp, freq, NULL) == n1, "first part");
    fmi2FMUstate s1 = NULL;
    EXPECT_OK(api.GetFMUstate(in.c, &s1), "fmi2GetFMUstate");
    fmi2Real t_blob = NAN; /* the time s1 holds */
    EXPECT_OK(api.GetRealStatus(in.c, fmi2LastSuccessfulTime, &t_blob), "fmi2GetRealStatus");
    EXPECT(s1 != NULL, "fmi2GetFMUstate gave NULL");
    EXPECT(run_sine(in.c, n1, n2, dt, amp, freq, a) == n2, "continuation A");
    EXPECT_OK(api.SetFMUstate(in.c, s1), "fmi2SetFMUstate");
    EXPECT(run_sine(in.c, n1, n2, dt, amp, freq, b) == n2, "continuation B");
    EXPECT(memcmp(a, b, sizeof(double) * N_OUT * (size_t)n2) == 0, "continuation after fmi2SetFMUstate differs");
    fmi2Real t_now = 0;
    api.GetRealStatus(in.c, fmi2LastSuccessfulTime, &t_now);
    EXPECT(fabs(t_now - (n1 + n2) * dt) < 1e-9, "time after the continuation %.17g", t_now);

    /* Overwriting an existing state, and restoring into another instance
     * (in a different state, with different parameters). */
    fmi2FMUstate s2 = NULL;
    EXPECT_OK(api.GetFMUstate(in.c, &s2), "fmi2GetFMUstate (second)");
    EXPECT_OK(api.SetFMUstate(in.c, s1), "fmi2SetFMUstate(s1)");
    fmi2FMUstate s1_again = s1;
    EXPECT_OK(api.GetFMUstate(in.c, &s1_again), "fmi2GetFMUstate into an existing state");
    EXPECT(s1_again == s1, "fmi2GetFMUstate into an existing state allocated a new one");
    EXPECT_OK(set_driver(other.c, 3), "other: driver two_dof");
    EXPECT_OK(set_real(other.c, VR_FCD, 55.0), "other: FCD");
    EXPECT_OK(api.SetFMUstate(other.c, s1), "fmi2SetFMUstate into a freshly instantiated instance");
    EXPECT(run_sine(other.c, n1, n2, dt, amp, freq, b) == n2, "continuation in the other instance");
    EXPECT(memcmp(a, b, sizeof(double) * N_OUT * (size_t)n2) == 0, "continuation in another instance differs");

    /* Serialise, deserialise, continue. */
    size_t size = 0;
    EXPECT_OK(api.SerializedFMUstateSize(in.c, s1, &size), "fmi2SerializedFMUstateSize");
    EXPECT(size > 16 && size < 100000, "implausible serialized size %zu", size);
    unsigned char *blob = calloc(1, size + 64), *edit = calloc(1, size + 64);
    if (!blob || !edit) {
        FAILED("out of memory");
        goto done;
    }
    EXPECT_OK(api.SerializeFMUstate(in.c, s1, (fmi2Byte *)blob, size), "fmi2SerializeFMUstate");
    {
        /* Too small a buffer is refused, and an error of this kind can be
         * left with fmi2SetFMUstate (FMI 2.0, 2.1.3). */
        unsigned char small[8];
        EXPECT_ERROR(&in, api.SerializeFMUstate(in.c, s1, (fmi2Byte *)small, sizeof small),
                     "fmi2SerializeFMUstate into 8 bytes");
        EXPECT_OK(api.SetFMUstate(in.c, s2), "fmi2SetFMUstate after an error");
        EXPECT_OK(api.DoStep(in.c, (n1 + n2) * dt, dt, fmi2True), "fmi2DoStep after recovering by fmi2SetFMUstate");
    }
    EXPECT_OK(api.Reset(in.c), "fmi2Reset");
    fmi2FMUstate s3 = NULL;
    EXPECT_OK(api.DeSerializeFMUstate(in.c, (const fmi2Byte *)blob, size, &s3), "fmi2DeSerializeFMUstate");
    EXPECT_OK(api.SetFMUstate(in.c, s3), "fmi2SetFMUstate(deserialized)");
    EXPECT(run_sine(in.c, n1, n2, dt, amp, freq, b) == n2, "continuation from the deserialized state");
    EXPECT(memcmp(a, b, sizeof(double) * N_OUT * (size_t)n2) == 0, "continuation from the deserialized state differs");
    {
        unsigned char *again = calloc(1, size);
        size_t size3 = 0;
        EXPECT_OK(api.SerializedFMUstateSize(in.c, s3, &size3), "fmi2SerializedFMUstateSize(deserialized)");
        EXPECT(size3 == size, "size of the deserialized state %zu != %zu", size3, size);
        if (again && size3 == size) {
            EXPECT_OK(api.SerializeFMUstate(in.c, s3, (fmi2Byte *)again, size), "fmi2SerializeFMUstate(again)");
            EXPECT(memcmp(again, blob, size) == 0, "serialize(deserialize(blob)) != blob");
        }
        free(again);
    }

    /* Refusals, on a victim instance; it must come back afterwards. */
    EXPECT_OK(initialize(victim.c, 0.0), "victim initialize");
    int refused_ok = 0;
    const int errors_before = victim.log.count[fmi2Error];
    const int failures_before = g_failed_checks;
    for (size_t len = 0; len < size; len++) { /* truncated: every length */
        char what[64];
        snprintf(what, sizeof what, "blob truncated to %zu bytes", len);
        expect_refused(&victim, blob, len, what);
    }
    for (size_t bit = 0; bit < 8 * size; bit++) { /* every single bit flipped */
        char what[64];
        memcpy(edit, blob, size);
        edit[bit / 8] ^= (unsigned char)(1u << (bit % 8));
        snprintf(what, sizeof what, "blob with bit %zu flipped", bit);
        expect_refused(&victim, edit, size, what);
    }
    refused_ok = g_failed_checks == failures_before;
    info("%zu truncated and %zu bit-flipped blobs of %zu bytes: %s (%d errors logged)", size, 8 * size, size,
         refused_ok ? "all refused" : "NOT all refused", victim.log.count[fmi2Error] - errors_before);
    {
        memcpy(edit, blob, size); /* longer than the layout, valid prefix */
        expect_refused(&victim, edit, size + 8, "blob with 8 extra bytes");
        expect_refused(&victim, edit, size + 1, "blob with 1 extra byte");
    }
    /* Resealed edits (valid checksum): header fields and values out of range
     * must be refused for what they are. */
    const int sealed = size > 64 && seal_matches(blob, size);
    EXPECT(sealed, "the blob's last 8 bytes are not FNV-1a 64 of the rest: update reseal() to the layout's checksum");
    if (sealed) { /* the header: magic 8, version 4, size 4, GUID 40, FMI state 4 */
        const uint32_t own = get_le32(blob + 8);
        const uint32_t versions[] = {0, own + 1, own + 2, own + 0x100, 0xFFFFFFFFu};
        for (size_t k = 0; k < sizeof versions / sizeof versions[0]; k++) {
            char what[64];
            if (versions[k] == own) continue;
            memcpy(edit, blob, size);
            put_le(edit + 8, versions[k], 4);
            reseal(edit, size);
            snprintf(what, sizeof what, "blob of layout version %u", (unsigned)versions[k]);
            expect_refused_sealed(&victim, edit, size, what);
            EXPECT(strstr(victim.log.last_error, "version") != NULL, "%s: message does not say version: %s", what,
                   victim.log.last_error);
        }
        memcpy(edit, blob, size);
        put_le(edit + 12, size + 8, 4);
        reseal(edit, size);
        expect_refused_sealed(&victim, edit, size, "blob declaring another size");
        memcpy(edit, blob, size);
        edit[0] = 'X';
        reseal(edit, size);
        expect_refused_sealed(&victim, edit, size, "blob with another magic");
        memcpy(edit, blob, size);
        edit[20] ^= 0x01; /* inside the GUID */
        reseal(edit, size);
        expect_refused_sealed(&victim, edit, size, "blob of another GUID");
        const int32_t states[] = {0, 32, 3, 99, -1}; /* 16, the error state, is a valid state to restore */
        for (size_t k = 0; k < sizeof states / sizeof states[0]; k++) {
            char what[64];
            memcpy(edit, blob, size);
            put_le(edit + 56, (uint32_t)states[k], 4);
            reseal(edit, size);
            snprintf(what, sizeof what, "blob with FMI state field %d", (int)states[k]);
            expect_refused_sealed(&victim, edit, size, what);
        }
        {
            /* longer than the layout, resealed at its new end */
            memcpy(edit, blob, size);
            memset(edit + size, 0, 8);
            reseal(edit, size + 8);
            expect_refused_sealed(&victim, edit, size + 8, "resealed blob with 8 extra bytes");
        }
    }
    /* Parameters out of range, each at the place the layout holds it. */
    if (sealed) {
        const struct {
            const char *what;
            fmi2ValueReference vr;
            int is_int;
            double a, b; /* two valid values, to find the field */
            double value; /* the bad one */
        } params[] = {
            {"driver = 7", VR_driver, 1, 1, 3, 7},
            {"damper_mount = 0", VR_damper_mount, 1, 1, 2, 0},
            {"max_internal_steps = 0", VR_max_internal_steps, 1, 100000, 54321, 0},
            {"body_count = 6", VR_body_count, 1, 0, 3, 6},
            {"body_parent_3 = 3", VR_body_parent_3, 1, 0, 2, 3},
            {"rtol = NaN", VR_rtol, 0, 1e-6, 3.3e-5, NAN},
            {"atol = 0", VR_atol, 0, 1e-9, 7.7e-8, 0.0},
            {"m0 = NaN", VR_m0, 0, 56.2, 61.3, NAN},
            {"m0 = inf", VR_m0, 0, 56.2, 61.3, INFINITY},
            {"m0 = -1", VR_m0, 0, 56.2, 61.3, -1.0},
            {"m0 = 0", VR_m0, 0, 56.2, 61.3, 0.0},
        };
        for (size_t k = 0; k < sizeof params / sizeof params[0]; k++) {
            const long offset = locate_parameter(params[k].vr, params[k].is_int, params[k].a, params[k].b);
            if (offset < 0) {
                FAILED("%s: the parameter has no place of its own in the serialised FMU state", params[k].what);
                continue;
            }
            char what[64];
            memcpy(edit, blob, size);
            put_field(edit, (size_t)offset, params[k].is_int, params[k].value);
            reseal(edit, size);
            snprintf(what, sizeof what, "resealed blob with %s", params[k].what);
            expect_refused_sealed(&victim, edit, size, what);
        }
    }
    /* The integrator's and the model's own state. The layout keeps them in
     * this order around a variable number of parameters and model states:
     * after the stop time (found as parameters are) stop_defined, time, step
     * size, then the model states from travel and its rate; counted from
     * the end (checksum 8, importer tolerance 8, u_out 8, du_set 4, du 8,
     * u 8) the modes stop, damper, friction and stop_impacts. The time
     * field must hold the blob's time, else the layout changed. */
    if (sealed) {
        const long stop = locate_field(set_stop_time, NULL, 0, 3.5, 7.25);
        const size_t tail = size - 8 - 8 - 8 - 4 - 8 - 8 - 16;
        unsigned char now[8];
        put_field(now, 0, 0, t_blob);
        if (stop < 0 || (size_t)stop + 44 > tail || memcmp(blob + stop + 12, now, 8) != 0) {
            FAILED("the serialised state's layout changed (version %u, %zu bytes): the time is not 12 bytes after "
                   "the stop time; update the integrator-state edits in fmi_driver_fmustate.c",
                   (unsigned)get_le32(blob + 8), size);
        } else {
            const size_t s = (size_t)stop;
            const struct {
                const char *what;
                size_t offset;
                int is_int;
                double value;
            } fields[] = {
                {"stop_defined = 2", s + 8, 1, 2}, {"time = NaN", s + 12, 0, NAN}, {"time = inf", s + 12, 0, INFINITY},
                {"h = -1", s + 20, 0, -1.0}, {"h = NaN", s + 20, 0, NAN}, {"travel = NaN", s + 28, 0, NAN},
                {"travel rate = -inf", s + 36, 0, -INFINITY}, {"stop mode = 2", tail, 1, 2},
                {"damper mode = -2", tail + 4, 1, -2}, {"friction mode = 5", tail + 8, 1, 5},
                {"stop_impacts = -1", tail + 12, 1, -1}, {"du_set = 2", size - 28, 1, 2},
            };
            for (size_t k = 0; k < sizeof fields / sizeof fields[0]; k++) {
                char what[64];
                memcpy(edit, blob, size);
                put_field(edit, fields[k].offset, fields[k].is_int, fields[k].value);
                reseal(edit, size);
                snprintf(what, sizeof what, "resealed blob with %s", fields[k].what);
                expect_refused_sealed(&victim, edit, size, what);
            }
        }
    }
    /* The victim is in the error state: a valid state brings it back. */
    {
        fmi2FMUstate s4 = NULL;
        EXPECT_OK(api.DeSerializeFMUstate(victim.c, (const fmi2Byte *)blob, size, &s4),
                  "fmi2DeSerializeFMUstate of the valid blob after refusals");
        EXPECT_OK(api.SetFMUstate(victim.c, s4), "fmi2SetFMUstate(valid) in the error state");
        EXPECT(run_sine(victim.c, n1, n2, dt, amp, freq, b) == n2, "victim continuation");
        EXPECT(memcmp(a, b, sizeof(double) * N_OUT * (size_t)n2) == 0, "victim continuation differs");
        api.FreeFMUstate(victim.c, &s4);
    }
    /* A state captured during initialization mode restores to it. */
    {
        EXPECT_OK(api.Reset(victim.c), "reset");
        EXPECT_OK(api.SetupExperiment(victim.c, fmi2False, 0, 0, fmi2False, 0), "setup");
        EXPECT_OK(api.EnterInitializationMode(victim.c), "enter");
        fmi2FMUstate si = NULL;
        EXPECT_OK(api.GetFMUstate(victim.c, &si), "fmi2GetFMUstate in initialization mode");
        EXPECT_OK(api.Reset(victim.c), "reset");
        EXPECT_OK(api.SetFMUstate(victim.c, si), "fmi2SetFMUstate(initialization mode)");
        EXPECT_OK(api.ExitInitializationMode(victim.c), "fmi2ExitInitializationMode after restoring");
        static double run[REF_STEPS * N_OUT];
        EXPECT(run_sine(victim.c, 0, REF_STEPS, REF_DT, REF_AMP, REF_FREQ, run) == REF_STEPS, "run");
        EXPECT(memcmp(run, g_ref, sizeof run) == 0, "run from a restored initialization-mode state differs");
        api.FreeFMUstate(victim.c, &si);
    }
    free(blob);
    free(edit);
    EXPECT_OK(api.FreeFMUstate(in.c, &s3), "fmi2FreeFMUstate(s3)");
done:
    EXPECT_OK(api.FreeFMUstate(in.c, &s1), "fmi2FreeFMUstate(s1)");
    EXPECT_OK(api.FreeFMUstate(in.c, &s2), "fmi2FreeFMUstate(s2)");
    EXPECT(s1 == NULL && s2 == NULL, "fmi2FreeFMUstate did not clear the pointers");
    EXPECT(live_blocks() == blocks0, "FMU states leaked %ld blocks", live_blocks() - blocks0);
    check_log_hygiene(&in);
    check_log_hygiene(&other);
    check_log_hygiene(&victim);
    inst_free(&in);
    inst_free(&other);
    inst_free(&victim);
    free(a);
    free(b);
}
