/*
 * The CiA 402 master of the runtime's drives (craneruntime/cia402_master.h).
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/cia402_master.h"
#include "craneruntime/status.h"
#include "craneruntime/wire_limits.h"

#define CW_FAULT_RESET_BIT ((uint16_t)0x0080U)
#define PER_MILLE_MAX (32767U) /* INT16: 0x6071 / 0x6077 */

typedef struct {
    uint16_t mask;
    uint16_t value;
    crane_cia402_state_t state;
} state_row_t;

crane_cia402_state_t crane_cia402_state_of(uint16_t statusword)
{
    /* CiA 402's statusword table, tested in this order (the first match) */
    static const state_row_t STATES[] = {
        {0x004FU, 0x0000U, CRANE_CIA402_NOT_READY},          {0x004FU, 0x0040U, CRANE_CIA402_SWITCH_ON_DISABLED},
        {0x006FU, 0x0021U, CRANE_CIA402_READY},              {0x006FU, 0x0023U, CRANE_CIA402_SWITCHED_ON},
        {0x006FU, 0x0027U, CRANE_CIA402_OPERATION_ENABLED},  {0x006FU, 0x0007U, CRANE_CIA402_QUICK_STOP_ACTIVE},
        {0x004FU, 0x000FU, CRANE_CIA402_FAULT_REACTION},     {0x004FU, 0x0008U, CRANE_CIA402_FAULT},
    };

    crane_cia402_state_t s = CRANE_CIA402_NOT_READY; /* a word no row matches: not usable */
    bool found = false;
    uint32_t i;
    for (i = 0U; (i < (uint32_t)(sizeof(STATES) / sizeof(STATES[0]))) && !found; i++) {
        if ((statusword & STATES[i].mask) == STATES[i].value) {
            s = STATES[i].state;
            found = true;
        }
    }
    return s;
}

const char *crane_cia402_state_name(crane_cia402_state_t state)
{
    static const char *const NAMES[] = {"not ready to switch on", "switch on disabled", "ready to switch on",
                                        "switched on", "operation enabled", "quick stop active",
                                        "fault reaction active", "fault"};
    const char *n = "?";
    if ((uint32_t)state < (uint32_t)(sizeof(NAMES) / sizeof(NAMES[0]))) {
        n = NAMES[state];
    }
    return n;
}

/* Towards ready to switch on (shutdown). */
static uint16_t to_ready(crane_cia402_state_t s)
{
    return (s == CRANE_CIA402_QUICK_STOP_ACTIVE) ? CRANE_CIA402_CW_DISABLE_VOLTAGE : CRANE_CIA402_CW_SHUTDOWN;
}

/* Towards switched on: shutdown from switch on disabled, then switch on (also disable operation). */
static uint16_t to_switched_on(crane_cia402_state_t s)
{
    uint16_t cw = CRANE_CIA402_CW_SWITCH_ON;
    if ((s == CRANE_CIA402_SWITCH_ON_DISABLED) || (s == CRANE_CIA402_NOT_READY)) {
        cw = CRANE_CIA402_CW_SHUTDOWN;
    } else if (s == CRANE_CIA402_QUICK_STOP_ACTIVE) {
        cw = CRANE_CIA402_CW_DISABLE_VOLTAGE; /* 12: leaves quick stop through switch on disabled */
    } else {
        /* ready, switched on, operation enabled: switch on / disable operation */
    }
    return cw;
}

uint16_t crane_cia402_controlword(crane_cia402_state_t state, crane_cia402_want_t want, bool fault_reset,
                                  uint16_t last_controlword)
{
    uint16_t cw = CRANE_CIA402_CW_DISABLE_VOLTAGE;
    if ((state == CRANE_CIA402_FAULT) || (state == CRANE_CIA402_FAULT_REACTION)) {
        if (fault_reset && (state == CRANE_CIA402_FAULT) && ((last_controlword & CW_FAULT_RESET_BIT) == 0U)) {
            cw = CRANE_CIA402_CW_FAULT_RESET;
        }
    } else if (want == CRANE_CIA402_WANT_READY) {
        cw = to_ready(state);
    } else if (want == CRANE_CIA402_WANT_SWITCHED_ON) {
        cw = to_switched_on(state);
    } else if (want == CRANE_CIA402_WANT_ENABLED) {
        /* from switched on (4), and from operation enabled (stays); from quick stop: 12 first */
        cw = ((state == CRANE_CIA402_SWITCHED_ON) || (state == CRANE_CIA402_OPERATION_ENABLED))
                 ? CRANE_CIA402_CW_ENABLE_OPERATION
                 : to_switched_on(state);
    } else {
        /* quick stop: from operation enabled (11) and while active; any other state has no torque
         * to stop: it is brought to switched on instead */
        cw = ((state == CRANE_CIA402_OPERATION_ENABLED) || (state == CRANE_CIA402_QUICK_STOP_ACTIVE))
                 ? CRANE_CIA402_CW_QUICK_STOP
                 : to_switched_on(state);
    }
    return cw;
}

crane_cia402_want_t crane_cia402_want_of(const crane_program_outputs_t *out, bool hoist)
{
    crane_cia402_want_t w = CRANE_CIA402_WANT_READY;
    if (out == NULL) {
        w = CRANE_CIA402_WANT_READY;
    } else if (!out->enable) {
        w = (out->mode == CRANE_WIRE_MODE_DISABLED) ? CRANE_CIA402_WANT_READY : CRANE_CIA402_WANT_SWITCHED_ON;
    } else if (hoist && (out->hoist_mode == CRANE_WIRE_HOIST_SPEED)) {
        w = CRANE_CIA402_WANT_QUICK_STOP; /* the SAFE_STOP ramp: the drive's quick stop ramp */
    } else if (!out->brake_release || (hoist && (out->hoist_mode == CRANE_WIRE_HOIST_HOLD))) {
        w = CRANE_CIA402_WANT_SWITCHED_ON; /* brake applied, no torque (the drive's brake sequence) */
    } else {
        w = CRANE_CIA402_WANT_ENABLED;
    }
    return w;
}

bool crane_cia402_reached(crane_cia402_state_t state, crane_cia402_want_t want)
{
    static const crane_cia402_state_t TARGET[] = {CRANE_CIA402_READY, CRANE_CIA402_SWITCHED_ON,
                                                  CRANE_CIA402_OPERATION_ENABLED, CRANE_CIA402_QUICK_STOP_ACTIVE};
    return ((uint32_t)want < 4U) && (state == TARGET[want]);
}

int32_t crane_cia402_drive_step(crane_cia402_drive_t *d, crane_cia402_want_t want, bool fault_reset, uint32_t bound,
                                uint16_t *controlword)
{
    int32_t st = CRANE_RT_OK;
    if ((d == NULL) || (controlword == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (bound == 0U) {
        st = CRANE_RT_E_CONFIG;
    } else {
        /* before the first statusword the drive is taken as switch on disabled (after its boot) */
        const crane_cia402_state_t s = d->seen ? crane_cia402_state_of(d->statusword) : CRANE_CIA402_SWITCH_ON_DISABLED;
        if (want != d->want) {
            d->want = want;
            d->waiting = 0U;
            d->timed_out = false;
        }
        if (d->seen && crane_cia402_reached(s, want)) {
            d->waiting = 0U;
            d->timed_out = false;
        } else if (d->waiting < bound) {
            d->waiting++;
        } else {
            d->timed_out = true;
        }
        d->controlword = crane_cia402_controlword(s, want, fault_reset, d->controlword);
        *controlword = d->controlword;
    }
    return st;
}

int32_t crane_cia402_drive_status(crane_cia402_drive_t *d, uint16_t statusword)
{
    int32_t st = CRANE_RT_OK;
    if (d == NULL) {
        st = CRANE_RT_E_NULL;
    } else {
        d->statusword = statusword;
        d->seen = true;
    }
    return st;
}

int32_t crane_cia402_scale_init(crane_cia402_scale_t *s, double ratio, double rated_torque, uint32_t max_torque)
{
    int32_t st = CRANE_RT_OK;
    if (s == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (!(isfinite(ratio) && (ratio > 0.0)) || !(isfinite(rated_torque) && (rated_torque > 0.0)) ||
               (max_torque == 0U) || (max_torque > PER_MILLE_MAX)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        s->ratio = ratio;
        s->rated_torque = rated_torque;
        s->max_torque = max_torque;
    }
    return st;
}

int32_t crane_cia402_per_mille(const crane_cia402_scale_t *s, double effort, int16_t *per_mille)
{
    int32_t st = CRANE_RT_OK;
    if ((s == NULL) || (per_mille == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        const double pm = round((effort / (s->rated_torque * s->ratio)) * 1000.0);
        const double lim = (double)s->max_torque;
        if (!(isfinite(pm) && (pm >= -lim) && (pm <= lim))) {
            st = CRANE_RT_E_RANGE;
        } else {
            *per_mille = (int16_t)pm;
        }
    }
    return st;
}

double crane_cia402_effort(const crane_cia402_scale_t *s, int32_t per_mille)
{
    double e = 0.0;
    if (s != NULL) {
        e = ((double)per_mille / 1000.0) * s->rated_torque * s->ratio;
    }
    return e;
}
