/* FMU state: get, set, free and serialisation for both FMI API files, in one
 * pointer-free, versioned, checksummed byte layout. Every parameter goes
 * through the generated variable table, so a new parameter is saved without
 * a change here (it changes STATE_SIZE: bump STATE_VERSION with the XML's
 * GUID). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_instance.h"
#include "fmu_registry.h"
#include "fmu_vars.h"

#define STATE_MAGIC "SEATSUSP"
/* Version 2 (0.2): every parameter through the variable table, and the
 * body tree's states. */
/* Version 3 (0.3): the damper models' states, the command inputs, the
 * floor velocity and the saturation count. */
#define STATE_VERSION 3u
#define STATE_HEADER (8 + 4 + 4 + 40)
#define STATE_SIZE                                                                                             \
    (STATE_HEADER + 4 /* state */ + N_REAL_PARAMETERS * 8 + N_INTEGER_PARAMETERS * 4 /* parameters */ +      \
     2 * 8 + 4 /* start, stop */ + (2 + MODEL_MAX_STATES) * 8 + 3 * 8 /* solver */ + 4 * 4 /* modes */ +     \
     N_COMMANDS * 8 + 8 + 8 /* commands, floor velocity, saturations */ + 3 * 8 + 4 /* input */ +             \
     8 /* importer tolerance */ + 8 /* checksum */)

typedef struct {
    unsigned char *p;
    size_t pos, size;
    int ok;
} Cursor;

static void put_u64(Cursor *c, uint64_t v)
{
    for (int i = 0; i < 8; i++) c->p[c->pos++] = (unsigned char)(v >> (8 * i)); /* little endian */
}
static void put_u32(Cursor *c, uint32_t v)
{
    for (int i = 0; i < 4; i++) c->p[c->pos++] = (unsigned char)(v >> (8 * i));
}
static void put_f64(Cursor *c, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, 8);
    put_u64(c, bits);
}
static void put_i32(Cursor *c, int v) { put_u32(c, (uint32_t)v); }

static uint64_t get_u64(Cursor *c)
{
    uint64_t v = 0;
    if (c->pos + 8 > c->size) {
        c->ok = 0;
        return 0;
    }
    for (int i = 0; i < 8; i++) v |= (uint64_t)c->p[c->pos++] << (8 * i);
    return v;
}
static uint32_t get_u32(Cursor *c)
{
    uint32_t v = 0;
    if (c->pos + 4 > c->size) {
        c->ok = 0;
        return 0;
    }
    for (int i = 0; i < 4; i++) v |= (uint32_t)c->p[c->pos++] << (8 * i);
    return v;
}
static double get_f64(Cursor *c)
{
    const uint64_t bits = get_u64(c);
    double v;
    memcpy(&v, &bits, 8);
    return v;
}
static int get_i32(Cursor *c) { return (int)(int32_t)get_u32(c); }

static uint64_t fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = 14695981039346656037ull; /* FNV-1a 64-bit offset basis */
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

/* The parameters in table order: the Real ones, then the Integer ones. */
static void put_parameters(Cursor *c, const ModelParams *p)
{
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < vars_count(); i++) {
            const VarInfo *v = vars_row(i);
            if (v->causality != VC_PARAMETER || (v->type == VT_REAL) != (pass == 0)) continue;
            if (pass == 0)
                put_f64(c, *vars_real_parameter((ModelParams *)p, v));
            else
                put_i32(c, *vars_integer_parameter((ModelParams *)p, v));
        }
}

static void get_parameters(Cursor *c, ModelParams *p)
{
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < vars_count(); i++) {
            const VarInfo *v = vars_row(i);
            if (v->causality != VC_PARAMETER || (v->type == VT_REAL) != (pass == 0)) continue;
            if (pass == 0)
                *vars_real_parameter(p, v) = get_f64(c);
            else
                *vars_integer_parameter(p, v) = get_i32(c);
        }
}

static void serialize(const Instance *inst, unsigned char *buf)
{
    Cursor c = {buf, 0, STATE_SIZE, 1};
    char guid[40] = {0};
    strncpy(guid, MODEL_GUID, sizeof guid - 1);
    memcpy(buf, STATE_MAGIC, 8);
    c.pos = 8;
    put_u32(&c, STATE_VERSION);
    put_u32(&c, (uint32_t)STATE_SIZE);
    memcpy(buf + c.pos, guid, 40);
    c.pos += 40;
    /* In stepFailed the instance is back at the failed step's start: the
     * state saved is that point, stepComplete, from which a master retries
     * (FMI 2.0 allows saving there; restoring stepFailed would only refuse
     * fmi2DoStep again). */
    put_i32(&c, inst->state == ST_STEP_FAILED ? ST_STEP : inst->state);
    put_parameters(&c, &inst->mc.m.p);
    put_f64(&c, inst->t_start);
    put_f64(&c, inst->t_stop);
    put_i32(&c, inst->stop_defined);
    put_f64(&c, inst->solver.t);
    put_f64(&c, inst->solver.h);
    for (int i = 0; i < MODEL_MAX_STATES; i++) put_f64(&c, inst->solver.y[i]);
    put_u64(&c, (uint64_t)inst->solver.steps);
    put_u64(&c, (uint64_t)inst->solver.rejected);
    put_u64(&c, (uint64_t)inst->solver.switches);
    /* (the modes and the input keep their place counted from the end) */
    for (int i = 0; i < N_COMMANDS; i++) put_f64(&c, inst->command_in[i]);
    put_f64(&c, inst->v_floor);
    put_u64(&c, (uint64_t)inst->command_saturated);
    put_i32(&c, inst->mc.modes.stop);
    put_i32(&c, inst->mc.modes.damper);
    put_i32(&c, inst->mc.modes.friction);
    put_i32(&c, inst->mc.modes.stop_impacts);
    put_f64(&c, inst->u);
    put_f64(&c, inst->du);
    put_i32(&c, inst->du_set);
    put_f64(&c, inst->u_out);
    put_f64(&c, inst->importer_rtol);
    put_u64(&c, fnv1a(buf, c.pos));
}

/* Validates a byte blob completely before anything is restored; a blob
 * that is truncated, corrupted, of another version or another FMU is
 * refused with the reason in msg. */
static int deserialize(Instance *inst, const unsigned char *buf, size_t size, char *msg, size_t msg_len)
{
    if (!buf || size < STATE_HEADER + 8) {
        snprintf(msg, msg_len, "FMU state of %lu bytes is truncated", (unsigned long)size);
        return 1;
    }
    if (memcmp(buf, STATE_MAGIC, 8) != 0) {
        snprintf(msg, msg_len, "not a SeatSuspension FMU state");
        return 1;
    }
    Cursor c = {(unsigned char *)buf, 8, size, 1};
    const uint32_t version = get_u32(&c), declared = get_u32(&c);
    if (version != STATE_VERSION) {
        snprintf(msg, msg_len, "FMU state layout version %u is not the supported version %u", version,
                 STATE_VERSION);
        return 1;
    }
    if (size != STATE_SIZE) {
        snprintf(msg, msg_len, "FMU state has %lu bytes, expected %u", (unsigned long)size, (unsigned)STATE_SIZE);
        return 1;
    }
    if (declared != STATE_SIZE) {
        snprintf(msg, msg_len, "FMU state declares %u bytes in its header, expected %u", (unsigned)declared,
                 (unsigned)STATE_SIZE);
        return 1;
    }
    char guid[40] = {0};
    strncpy(guid, MODEL_GUID, sizeof guid - 1);
    if (memcmp(buf + c.pos, guid, 40) != 0) {
        snprintf(msg, msg_len, "FMU state belongs to another FMU (GUID mismatch)");
        return 1;
    }
    c.pos += 40;
    {
        Cursor tail = {(unsigned char *)buf, size - 8, size, 1};
        if (get_u64(&tail) != fnv1a(buf, size - 8)) {
            snprintf(msg, msg_len, "FMU state checksum mismatch (corrupted)");
            return 1;
        }
    }

    Instance t = *inst; /* restore into a copy; commit only if all is valid */
    t.state = get_i32(&c);
    get_parameters(&c, &t.mc.m.p);
    t.t_start = get_f64(&c);
    t.t_stop = get_f64(&c);
    t.stop_defined = get_i32(&c);
    t.solver.t = get_f64(&c);
    t.solver.h = get_f64(&c);
    for (int i = 0; i < MODEL_MAX_STATES; i++) t.solver.y[i] = get_f64(&c);
    t.solver.steps = (long)get_u64(&c);
    t.solver.rejected = (long)get_u64(&c);
    t.solver.switches = (long)get_u64(&c);
    for (int i = 0; i < N_COMMANDS; i++) t.command_in[i] = get_f64(&c);
    t.v_floor = get_f64(&c);
    const uint64_t saturated = get_u64(&c);
    t.command_saturated = saturated > 0x7fffffffu ? -1 : (int)saturated;
    t.mc.modes.stop = get_i32(&c);
    t.mc.modes.damper = get_i32(&c);
    t.mc.modes.friction = get_i32(&c);
    t.mc.modes.stop_impacts = get_i32(&c);
    t.u = get_f64(&c);
    t.du = get_f64(&c);
    t.du_set = get_i32(&c);
    t.u_out = get_f64(&c);
    t.importer_rtol = get_f64(&c);
    if (!c.ok || c.pos != size - 8) {
        snprintf(msg, msg_len, "FMU state layout is inconsistent");
        return 1;
    }
    const int valid_state = t.state == ST_INSTANTIATED || t.state == ST_INIT || t.state == ST_STEP ||
                            t.state == ST_TERMINATED || t.state == ST_ERROR;
    int valid = valid_state && abs(t.mc.modes.stop) <= 1 && abs(t.mc.modes.damper) <= 1 &&
                abs(t.mc.modes.friction) <= 1 && t.mc.modes.stop_impacts >= 0 && t.command_saturated >= 0 &&
                (t.du_set == 0 || t.du_set == 1) &&
                (t.stop_defined == 0 || t.stop_defined == 1);
    /* The numbers an integration continues from; an error state may hold
     * the non-finite state that caused the error. */
    if (t.state != ST_ERROR) {
        valid = valid && isfinite(t.solver.t) && t.solver.h >= 0.0 && isfinite(t.solver.h);
        valid = valid && t.solver.steps >= 0 && t.solver.rejected >= 0 && t.solver.switches >= 0;
        for (int i = 0; i < MODEL_MAX_STATES; i++) valid = valid && isfinite(t.solver.y[i]);
        valid = valid && isfinite(t.v_floor);
    }
    if (!valid) {
        snprintf(msg, msg_len, "FMU state holds values out of range");
        return 1;
    }
    /* A state saved after a successful initialisation must hold settings
     * that passed its checks. The input is restored as it was set, finite
     * or not: fmi2DoStep refuses a non-finite one, as it would have. An
     * error state may hold anything; it can only be read, reset or left. */
    const int integrated = t.state == ST_STEP || t.state == ST_TERMINATED;
    if (integrated && fmu_check_settings(&t, msg, msg_len)) return 1;
    model_prepare(&t.mc.m);
    /* The modes an integration continues in must be those of its state: a
     * blob resealed with, say, a locked suspension moving at 5 m/s would
     * otherwise be integrated as if nothing were wrong. */
    if (integrated && model_check_modes(&t.mc.m, &t.mc.modes, t.solver.y, msg, msg_len)) return 1;
    t.solver.rtol = fmu_effective_rtol(&t);
    t.solver.atol = t.mc.m.p.atol;
    *inst = t;
    return 0;
}

/* An FMU state: the serialised bytes, on its instance's list so that
 * fmi2FreeInstance frees the states the importer did not. */
struct StateBlob {
    Instance *owner;
    StateBlob *next;
    unsigned char bytes[STATE_SIZE];
};
/* A live state is one in the registry (fmu_registry.h): a freed one, or
 * one of a freed instance, is refused without being read. */
#define LIVE(blob) registry_has((blob), HANDLE_STATE)

static StateBlob *new_blob(Instance *inst)
{
    StateBlob *blob = (StateBlob *)fmu_alloc(inst, sizeof(StateBlob));
    if (!blob) return NULL;
    if (registry_add(blob, HANDLE_STATE)) {
        fmu_free(inst, blob);
        return NULL;
    }
    blob->owner = inst;
    blob->next = inst->states;
    inst->states = blob;
    return blob;
}

static void free_blob(StateBlob *blob)
{
    Instance *owner = blob->owner;
    for (StateBlob **p = &owner->states; *p; p = &(*p)->next)
        if (*p == blob) {
            *p = blob->next;
            break;
        }
    registry_remove(blob, HANDLE_STATE);
    fmu_free(owner, blob);
}

void fmu_free_states(Instance *inst)
{
    while (inst->states) free_blob(inst->states);
}

FmuStatus fmu_get_state(Instance *inst, const char *function, void **state)
{
    if (!state) return fmu_fail(inst, "%s: FMUstate is NULL", function);
    StateBlob *blob = (StateBlob *)*state;
    if (blob && !LIVE(blob)) return fmu_fail(inst, "%s: not a state of this FMU", function);
    if (!blob && !(blob = new_blob(inst))) return fmu_fail(inst, "%s: out of memory", function);
    serialize(inst, blob->bytes);
    *state = blob;
    return FMU_OK;
}

FmuStatus fmu_set_state(Instance *inst, const char *function, const void *state)
{
    const StateBlob *blob = (const StateBlob *)state;
    if (!LIVE(blob)) return fmu_fail(inst, "%s: not a state of this FMU", function);
    char msg[256];
    if (deserialize(inst, blob->bytes, STATE_SIZE, msg, sizeof msg)) return fmu_fail(inst, "%s: %s", function, msg);
    return FMU_OK;
}

FmuStatus fmu_free_state(Instance *inst, const char *function, void **state)
{
    if (!state || !*state) return FMU_OK;
    StateBlob *blob = (StateBlob *)*state;
    if (!LIVE(blob)) return fmu_fail(inst, "%s: not a state of this FMU", function);
    free_blob(blob);
    *state = NULL;
    return FMU_OK;
}

FmuStatus fmu_serialized_state_size(Instance *inst, const char *function, const void *state, size_t *size)
{
    if (!LIVE(state) || !size) return fmu_fail(inst, "%s: invalid arguments", function);
    *size = STATE_SIZE;
    return FMU_OK;
}

FmuStatus fmu_serialize_state(Instance *inst, const char *function, const void *state, unsigned char *buf,
                              size_t size)
{
    const StateBlob *blob = (const StateBlob *)state;
    if (!LIVE(blob) || !buf) return fmu_fail(inst, "%s: invalid arguments", function);
    if (size < STATE_SIZE)
        return fmu_fail(inst, "%s: buffer of %lu bytes, %u needed", function, (unsigned long)size,
                        (unsigned)STATE_SIZE);
    memcpy(buf, blob->bytes, STATE_SIZE);
    return FMU_OK;
}

FmuStatus fmu_deserialize_state(Instance *inst, const char *function, const unsigned char *buf, size_t size,
                                void **state)
{
    if (!state) return fmu_fail(inst, "%s: FMUstate is NULL", function);
    /* Validate into a scratch instance, so a bad blob is refused here. */
    Instance scratch = *inst;
    char msg[256];
    if (deserialize(&scratch, buf, size, msg, sizeof msg)) return fmu_fail(inst, "%s: %s", function, msg);
    StateBlob *blob = (StateBlob *)*state;
    if (blob && !LIVE(blob)) return fmu_fail(inst, "%s: not a state of this FMU", function);
    if (!blob && !(blob = new_blob(inst))) return fmu_fail(inst, "%s: out of memory", function);
    memcpy(blob->bytes, buf, STATE_SIZE);
    *state = blob;
    return FMU_OK;
}
