/*
 * The payload mass from the load cell and its supervision (craneruntime/load.h). Pure.
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/load.h"

/* Below half of g the sample would amplify the force noise (a hoist braking a falling grab):
 * no sample is taken then. */
#define MIN_EFFECTIVE_G_FRACTION 0.5

crane_rt_status_t crane_load_config_check(const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (cfg == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (!cfg->load.supervise && !cfg->load.measured) {
        st = CRANE_RT_OK; /* no load cell: nothing of it is used */
    } else if (cfg->load.measured && !cfg->load.supervise) {
        /* a measured mass from an unsupervised cell would plan with a silent cell's last value */
        st = crane_rt_fail(diag, "cycle.mass_source = measured needs can.load_cell = required", 0.0, 1.0, 1.0);
    } else if (!crane_rt_in_range(cfg->load.overload_factor, 1.0, 2.0)) {
        st = crane_rt_fail(diag, "cycle.overload_factor", cfg->load.overload_factor, 1.0, 2.0);
    } else if (!crane_rt_in_range(cfg->load.change_tolerance, 0.01, 1.0)) {
        st = crane_rt_fail(diag, "cycle.load_change_tolerance", cfg->load.change_tolerance, 0.01, 1.0);
    } else if ((cfg->load.window_cycles < 1U) || (cfg->load.window_cycles > CRANE_LOAD_WINDOW_MAX)) {
        st = crane_rt_fail(diag, "cycle.load_window_cycles", (double)cfg->load.window_cycles, 1.0,
                           (double)CRANE_LOAD_WINDOW_MAX);
    } else if ((cfg->load.stuck_cycles < 1U) || (cfg->load.stuck_cycles > 10000U)) {
        st = crane_rt_fail(diag, "safety.load_stuck_cycles", (double)cfg->load.stuck_cycles, 1.0, 10000.0);
    } else {
        st = CRANE_RT_OK;
    }
    return st;
}

double crane_load_rated_mass(const crane_program_config_t *cfg)
{
    double m = 0.0;
    if (cfg != NULL) {
        m = (cfg->kind == CRANE_MACHINE_HARBOUR) ? cfg->transfer_machine.harbour.m : cfg->transfer_machine.bridge.m;
    }
    return m;
}

static uint32_t window_of(const crane_program_config_t *cfg)
{
    uint32_t n = cfg->load.window_cycles;
    if (n < 1U) {
        n = 1U;
    } else if (n > CRANE_LOAD_WINDOW_MAX) {
        n = CRANE_LOAD_WINDOW_MAX;
    } else {
        /* in range */
    }
    return n;
}

/* The cell silent or stuck. */
static bool cell_failed(const crane_load_t *ld, const crane_program_config_t *cfg)
{
    return (ld->silent >= cfg->feedback_timeout_cycles) || (ld->same >= cfg->load.stuck_cycles);
}

/* One mass sample from the frame; false when none can be formed this scan. */
static bool mass_sample(crane_load_t *ld, const crane_program_config_t *cfg, const crane_rt_supervision_t *sv,
                        const crane_program_inputs_t *in, double *m)
{
    bool ok = false;
    double accel = 0.0;
    const double v = sv->meas[CRANE_AXIS_HOIST].velocity;
    if (sv->meas_seen[CRANE_AXIS_HOIST]) {
        if (ld->speed_seen) {
            accel = (v - ld->last_hoist_speed) / cfg->period;
        }
        ld->last_hoist_speed = v;
        ld->speed_seen = true;
    }
    if (in->load_valid && (isfinite(in->load_force) != 0)) {
        const double psi = sv->meas_seen[CRANE_AXIS_ROPESENS] ? sv->meas[CRANE_AXIS_ROPESENS].position : 0.0;
        const double g_eff = cfg->g - accel;
        if ((isfinite(g_eff) != 0) && (g_eff > (MIN_EFFECTIVE_G_FRACTION * cfg->g)) && (isfinite(psi) != 0)) {
            *m = (in->load_force * cos(psi)) / g_eff;
            ok = true;
        }
    }
    return ok;
}

crane_cause_t crane_load_update(crane_load_t *ld, const crane_program_config_t *cfg,
                                const crane_rt_supervision_t *sv, const crane_program_inputs_t *in, bool at_rest,
                                bool transfer)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    if ((ld != NULL) && (cfg != NULL) && (sv != NULL) && (in != NULL) && cfg->load.supervise) {
        const uint32_t n = window_of(cfg);
        double m = 0.0;
        if (mass_sample(ld, cfg, sv, in, &m)) {
            ld->sample[ld->head] = m;
            ld->head = (ld->head + 1U) % n;
            ld->filled = (ld->filled < n) ? (ld->filled + 1U) : n;
            ld->rest_run = at_rest ? ((ld->rest_run < n) ? (ld->rest_run + 1U) : n) : 0U;
        } else {
            ld->rest_run = 0U; /* a gap: the window is no longer one stretch at rest */
        }
        if (in->load_valid) {
            /* stuck: a live cell's noise and the rope's dynamics change every reading while moving */
            if (ld->seen && (in->load_force == ld->last_force)) {
                if (!at_rest && (ld->same < cfg->load.stuck_cycles)) {
                    ld->same++;
                }
            } else {
                ld->same = 0U;
            }
            ld->last_force = in->load_force;
            ld->seen = true;
            ld->silent = 0U;
        } else if (ld->silent < cfg->feedback_timeout_cycles) {
            ld->silent++;
        } else {
            /* saturated: silent */
        }
        if (cell_failed(ld, cfg)) {
            c = CRANE_CAUSE_LOAD_CELL;
        } else if (transfer && (ld->filled > 0U) &&
                   (fabs(crane_load_mean(ld, cfg) - ld->handover_mass) >
                    (cfg->load.change_tolerance * crane_load_rated_mass(cfg)))) {
            c = CRANE_CAUSE_LOAD_CHANGE;
        } else {
            c = CRANE_CAUSE_NONE;
        }
    }
    return c;
}

double crane_load_mean(const crane_load_t *ld, const crane_program_config_t *cfg)
{
    double mean = 0.0;
    if ((ld != NULL) && (cfg != NULL) && (ld->filled > 0U)) {
        double sum = 0.0;
        uint32_t i;
        /* summed afresh each time: a running sum would drift by its rounding over a long shift */
        for (i = 0U; i < ld->filled; i++) {
            sum += ld->sample[i];
        }
        mean = sum / (double)ld->filled;
    }
    return mean;
}

bool crane_load_estimate(const crane_load_t *ld, const crane_program_config_t *cfg, double *mass)
{
    bool ok = false;
    if ((ld != NULL) && (cfg != NULL) && (mass != NULL) && cfg->load.supervise) {
        const uint32_t n = window_of(cfg);
        if ((ld->filled >= n) && (ld->rest_run >= n) && (ld->silent == 0U)) {
            *mass = crane_load_mean(ld, cfg);
            ok = (isfinite(*mass) != 0);
        }
    }
    return ok;
}

bool crane_load_weighing(const crane_load_t *ld, const crane_program_config_t *cfg)
{
    bool w = false;
    double m = 0.0;
    if ((ld != NULL) && (cfg != NULL) && cfg->load.supervise) {
        w = !cell_failed(ld, cfg) && !crane_load_estimate(ld, cfg, &m);
    }
    return w;
}

crane_rt_status_t crane_load_check_start(crane_load_t *ld, const crane_program_config_t *cfg, bool waited,
                                         double *mass, const char **text, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((ld == NULL) || (cfg == NULL) || (mass == NULL) || (text == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        const double limit = cfg->load.overload_factor * crane_load_rated_mass(cfg);
        double m = 0.0;
        if (cell_failed(ld, cfg)) {
            *text = waited ? "start rejected: load cell silent or stuck while weighing the grab (cycle.load_wait)"
                           : "start rejected: load cell silent or stuck";
            st = crane_rt_fail(diag, "can.load_cell (RopeLoad 0x286)", (double)ld->silent, 0.0,
                               (double)cfg->feedback_timeout_cycles);
        } else if (!crane_load_estimate(ld, cfg, &m)) {
            *text = waited ? "start rejected: no payload mass from the load cell within cycle.load_wait (at rest for "
                             "cycle.load_window_cycles)"
                           : "start rejected: payload mass not yet estimated (load cell at rest for cycle.load_window_cycles)";
            st = crane_rt_fail(diag, "cycle.load_window_cycles (scans at rest)", (double)ld->rest_run,
                               (double)window_of(cfg), (double)CRANE_LOAD_WINDOW_MAX);
        } else if (m > limit) {
            *text = "start rejected: overload, payload mass above cycle.overload_factor x rated mass m";
            st = crane_rt_fail(diag, "load: payload mass [kg] (limit cycle.overload_factor x crane.ini m)", m, 0.0,
                               limit);
        } else {
            *mass = m;
            ld->handover_mass = m;
        }
    }
    return st;
}

void crane_load_trip_text(const crane_load_t *ld, const crane_program_config_t *cfg, crane_cause_t cause,
                          const char **text, crane_diag_t *diag)
{
    if ((ld != NULL) && (cfg != NULL) && (text != NULL)) {
        if (cause == CRANE_CAUSE_LOAD_CHANGE) {
            const double tol = cfg->load.change_tolerance * crane_load_rated_mass(cfg);
            *text = "payload mass changed during the transfer beyond cycle.load_change_tolerance x m";
            (void)crane_rt_fail(diag, "load: payload mass [kg] (the handover's +- cycle.load_change_tolerance x m)",
                                crane_load_mean(ld, cfg), ld->handover_mass - tol, ld->handover_mass + tol);
        } else if (ld->silent >= cfg->feedback_timeout_cycles) {
            *text = "load cell silent: no valid RopeLoad frame";
            (void)crane_rt_fail(diag, "load: scans without a valid RopeLoad (safety.feedback_timeout_cycles)",
                                (double)ld->silent, 0.0, (double)cfg->feedback_timeout_cycles - 1.0);
        } else {
            *text = "load cell stuck: reading frozen while the rope moves";
            (void)crane_rt_fail(diag, "load: scans of an unchanged reading in motion (safety.load_stuck_cycles)",
                                (double)ld->same, 0.0, (double)cfg->load.stuck_cycles - 1.0);
        }
    }
}
