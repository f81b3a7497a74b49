/* Direct feedthrough as ModelStructure declares it: an output the model
 * description does not declare dependent on a_floor must not change when
 * only the input changes (the outputs and their declared dependencies come
 * from modelDescription.xml through fmi_driver_generated.h). */
#include <stdio.h>
#include <string.h>

#include "fmi_driver.h"

static void compare_feedthrough(Inst *in, double u_restore, int *changed_dependent, const char *where)
{
    const double probes[] = {0.0, 40.0, -40.0, 1e4, 1e-3};
    double base[N_OUT], out[N_OUT];
    read_outputs(in->c, base);
    for (size_t p = 0; p < sizeof probes / sizeof probes[0]; p++) {
        set_input(in->c, probes[p]);
        read_outputs(in->c, out);
        for (int k = 0; k < N_OUT; k++) {
            const int same = memcmp(&out[k], &base[k], sizeof(double)) == 0;
            if (!same && !OUTPUTS[k].feedthrough)
                FAILED("%s: %s changed with a_floor alone (%.17g -> %.17g at a_floor = %g) but ModelStructure "
                       "declares no dependency", where, OUTPUTS[k].name, base[k], out[k], probes[p]);
            if (!same && OUTPUTS[k].feedthrough) changed_dependent[k]++;
        }
    }
    set_input(in->c, u_restore);
    read_outputs(in->c, out);
    EXPECT(memcmp(out, base, sizeof out) == 0, "%s: outputs differ after restoring the input", where);
}

/* A body tree of five masses (parents m0, 1, 1, 2, m0) on a contact element,
 * and one of two masses without one: every output of the tree is in play. */
static void set_body_tree(fmi2Component c, int with_contact)
{
    const fmi2ValueReference mass[] = {VR_body_mass_1, VR_body_mass_2, VR_body_mass_3, VR_body_mass_4,
                                       VR_body_mass_5};
    const fmi2ValueReference k[] = {VR_body_k_1, VR_body_k_2, VR_body_k_3, VR_body_k_4, VR_body_k_5};
    const fmi2ValueReference cc[] = {VR_body_c_1, VR_body_c_2, VR_body_c_3, VR_body_c_4, VR_body_c_5};
    const fmi2ValueReference parent[] = {VR_body_parent_1, VR_body_parent_2, VR_body_parent_3, VR_body_parent_4,
                                         VR_body_parent_5};
    const int parents[] = {0, 1, 1, 2, 0};
    const int n = with_contact ? 5 : 2;
    set_driver(c, 4);
    set_int(c, VR_body_count, n);
    for (int i = 0; i < n; i++) {
        set_real(c, mass[i], 30.0 - 5.0 * i);
        set_real(c, k[i], 5e4 - 6e3 * i);
        set_real(c, cc[i], 1000.0 - 150.0 * i);
        set_int(c, parent[i], parents[i]);
    }
    if (with_contact) {
        set_real(c, VR_contact_k, 8e4);
        set_real(c, VR_contact_c, 400.0);
    }
}

void scenario_feedthrough(void)
{
    static const struct {
        int driver, mount, contact;
        double stiction_ratio; /* 0: the start value */
        const char *what;
    } configs[] = {
        {1, 1, 0, 0.0, "rigid"},
        {2, 1, 0, 0.0, "one_dof"},
        {3, 2, 0, 0.0, "two_dof, variable angle"},
        {1, 2, 0, 2.0, "rigid, variable angle, stiction ratio 2"},
        {4, 1, 1, 0.0, "body tree of 5 on a contact element"},
        {4, 2, 0, 0.0, "body tree of 2, variable angle"},
    };
    int changed[N_OUT] = {0};
    for (size_t cfg = 0; cfg < sizeof configs / sizeof configs[0]; cfg++) {
        Inst in;
        if (!inst_new(&in, "feedthrough", fmi2False)) {
            FAILED("fmi2Instantiate returned NULL");
            return;
        }
        if (configs[cfg].driver == 4)
            set_body_tree(in.c, configs[cfg].contact);
        else
            set_driver(in.c, configs[cfg].driver);
        set_int(in.c, VR_damper_mount, configs[cfg].mount);
        if (configs[cfg].stiction_ratio > 0) set_real(in.c, VR_stiction_ratio, configs[cfg].stiction_ratio);
        EXPECT_OK(api.SetupExperiment(in.c, fmi2False, 0, 0, fmi2False, 0), "setup");
        EXPECT_OK(api.EnterInitializationMode(in.c), "enter");
        compare_feedthrough(&in, 0.0, changed, "initialization mode");
        const fmi2Status st = api.ExitInitializationMode(in.c);
        if (st != fmi2OK) {
            FAILED("%s: fmi2ExitInitializationMode returned %s: %s", configs[cfg].what, status_name(st),
                   in.log.last_error);
            inst_free(&in);
            continue;
        }
        const double dt = 1e-3;
        const int n = g_quick ? 600 : 2000;
        for (int k = 0; k < n; k++) {
            /* a sine that ramps up: locked at first, then sliding, then into the stops */
            const double amp = 0.5 + 60.0 * k / n;
            const double u = sine_at(k, dt, amp, 1.7);
            set_input(in.c, u);
            if (k % 7 == 0) {
                char where[96];
                snprintf(where, sizeof where, "%s, t = %g s", configs[cfg].what, k * dt);
                compare_feedthrough(&in, u, changed, where);
            }
            if (api.DoStep(in.c, k * dt, dt, fmi2True) != fmi2OK) {
                FAILED("%s: fmi2DoStep failed at t = %g: %s", configs[cfg].what, k * dt, in.log.last_error);
                break;
            }
        }
        check_log_hygiene(&in);
        inst_free(&in);
    }
    char line[1024] = "";
    for (int k = 0; k < N_OUT; k++)
        if (OUTPUTS[k].feedthrough) {
            const size_t used = strlen(line);
            snprintf(line + used, sizeof line - used, "%s%s %d", used ? ", " : "", OUTPUTS[k].name, changed[k]);
        }
    info("declared feedthrough outputs, times they changed with the input alone: %s", line);
}
