/*
 * cmocka tests of the runtime as CiA 402 master ([can] profile = cia402; craneruntime/cia402_master.h
 * and the canmap's profile) over the CAN port's memory double:
 * - the statusword states by CiA 402's mask / value table, whatever the other bits;
 * - the controlword: one transition at a time towards what the program asks, from every state, the
 *   fault reset only on a rising edge of bit 7, never out of fault reaction;
 * - what the program's outputs ask of each drive (disabled, held, braked, enabled, the hoist's stop
 *   ramp as quick stop);
 * - the bounded wait: a drive not showing the state within its bound is a refusal naming the node and
 *   its statusword, and the supervision's drive fault; it clears when the state shows;
 * - the force / torque -> per-mille conversion: rounding to the step, the configured max torque and
 *   INT16 as limits, NaN refused, never clamped; the inverse;
 * - on the wire: no Command frame, each drive's RPDO with the controlword, the mode and the target,
 *   the drive TPDOs into the program's inputs, wrong length or range rejected.
 *
 * Frames are read and written byte by byte from the PDO maps of docs/CAN.md (little endian: RPDO1 of
 * a torque drive = controlword u16, mode i8, target torque i16), not with the codec.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/can_port_mem.h"
#include "craneruntime/canmap.h"
#include "craneruntime/cia402_master.h"
#include "craneruntime/supervision.h"
#include "craneruntime/wire_limits.h"

static crane_can_port_t port;
static crane_canmap_t map;

/* ---- states ---------------------------------------------------------------------------------- */
typedef struct {
    uint16_t mask;
    uint16_t value;
    crane_cia402_state_t state;
} row_t;

/* /work/shared/design/CANOPEN.md's table */
static const row_t TABLE[] = {
    {0x4FU, 0x00U, CRANE_CIA402_NOT_READY},         {0x4FU, 0x40U, CRANE_CIA402_SWITCH_ON_DISABLED},
    {0x6FU, 0x21U, CRANE_CIA402_READY},             {0x6FU, 0x23U, CRANE_CIA402_SWITCHED_ON},
    {0x6FU, 0x27U, CRANE_CIA402_OPERATION_ENABLED}, {0x6FU, 0x07U, CRANE_CIA402_QUICK_STOP_ACTIVE},
    {0x4FU, 0x0FU, CRANE_CIA402_FAULT_REACTION},    {0x4FU, 0x08U, CRANE_CIA402_FAULT},
};

static void test_states_by_mask_whatever_the_other_bits(void **state)
{
    (void)state;
    for (uint32_t i = 0U; i < (uint32_t)(sizeof(TABLE) / sizeof(TABLE[0])); i++) {
        /* every combination of the bits outside the mask: voltage enabled, warning, remote, limit ... */
        for (uint32_t other = 0U; other < 0x10000U; other += 0x0101U) {
            const uint16_t sw = (uint16_t)((TABLE[i].value & TABLE[i].mask) | (other & (uint16_t)~TABLE[i].mask));
            assert_int_equal(crane_cia402_state_of(sw), TABLE[i].state);
        }
        assert_string_not_equal(crane_cia402_state_name(TABLE[i].state), "?");
    }
    assert_string_equal(crane_cia402_state_name(CRANE_CIA402_OPERATION_ENABLED), "operation enabled");
    assert_string_equal(crane_cia402_state_name((crane_cia402_state_t)99), "?");
}

/* ---- controlword ------------------------------------------------------------------------------ */
/* The device's reaction (CiA 402 transitions), to drive the master's output in a loop. */
static crane_cia402_state_t device(crane_cia402_state_t s, uint16_t cw, uint16_t last)
{
    crane_cia402_state_t n = s;
    if (s == CRANE_CIA402_FAULT) {
        n = (((cw & 0x80U) != 0U) && ((last & 0x80U) == 0U)) ? CRANE_CIA402_SWITCH_ON_DISABLED : s;
    } else if ((cw & 0x02U) == 0U) {
        n = CRANE_CIA402_SWITCH_ON_DISABLED;
    } else if ((cw & 0x04U) == 0U) {
        n = (s == CRANE_CIA402_OPERATION_ENABLED) ? CRANE_CIA402_QUICK_STOP_ACTIVE : CRANE_CIA402_SWITCH_ON_DISABLED;
    } else if ((cw & 0x07U) == 0x06U) {
        n = CRANE_CIA402_READY;
    } else if (((cw & 0x0FU) == 0x07U) && ((s == CRANE_CIA402_READY) || (s == CRANE_CIA402_OPERATION_ENABLED))) {
        n = CRANE_CIA402_SWITCHED_ON;
    } else if (((cw & 0x0FU) == 0x0FU) && (s == CRANE_CIA402_SWITCHED_ON)) {
        n = CRANE_CIA402_OPERATION_ENABLED;
    } else {
        /* no transition */
    }
    return n;
}

static void test_controlword_reaches_every_want_from_every_state(void **state)
{
    (void)state;
    for (uint32_t from = (uint32_t)CRANE_CIA402_SWITCH_ON_DISABLED; from <= (uint32_t)CRANE_CIA402_FAULT; from++) {
        if (from == (uint32_t)CRANE_CIA402_FAULT_REACTION) {
            continue;
        }
        for (uint32_t w = 0U; w < 4U; w++) {
            crane_cia402_state_t s = (crane_cia402_state_t)from;
            uint16_t last = 0U;
            uint32_t steps = 0U;
            while (!crane_cia402_reached(s, (crane_cia402_want_t)w) && (steps < 8U)) {
                const uint16_t cw = crane_cia402_controlword(s, (crane_cia402_want_t)w, true, last);
                s = device(s, cw, last);
                last = cw;
                steps++;
            }
            if ((w == (uint32_t)CRANE_CIA402_WANT_QUICK_STOP) && (from != (uint32_t)CRANE_CIA402_OPERATION_ENABLED) &&
                (from != (uint32_t)CRANE_CIA402_QUICK_STOP_ACTIVE)) {
                /* nothing to stop: the master brings it to switched on instead */
                assert_int_equal(s, CRANE_CIA402_SWITCHED_ON);
            } else {
                assert_true(crane_cia402_reached(s, (crane_cia402_want_t)w));
                /* at most: fault reset, shutdown, switch on, enable operation */
                assert_true(steps <= 4U);
            }
        }
    }
}

static void test_controlword_values(void **state)
{
    (void)state;
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_SWITCH_ON_DISABLED, CRANE_CIA402_WANT_ENABLED, false, 0U),
                     CRANE_CIA402_CW_SHUTDOWN);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_READY, CRANE_CIA402_WANT_ENABLED, false, 6U),
                     CRANE_CIA402_CW_SWITCH_ON);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_SWITCHED_ON, CRANE_CIA402_WANT_ENABLED, false, 7U),
                     CRANE_CIA402_CW_ENABLE_OPERATION);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_OPERATION_ENABLED, CRANE_CIA402_WANT_SWITCHED_ON, false, 15U),
                     CRANE_CIA402_CW_SWITCH_ON); /* disable operation */
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_OPERATION_ENABLED, CRANE_CIA402_WANT_QUICK_STOP, false, 15U),
                     CRANE_CIA402_CW_QUICK_STOP);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_QUICK_STOP_ACTIVE, CRANE_CIA402_WANT_READY, false, 2U),
                     CRANE_CIA402_CW_DISABLE_VOLTAGE);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_QUICK_STOP_ACTIVE, CRANE_CIA402_WANT_ENABLED, false, 2U),
                     CRANE_CIA402_CW_DISABLE_VOLTAGE);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_OPERATION_ENABLED, CRANE_CIA402_WANT_READY, false, 15U),
                     CRANE_CIA402_CW_SHUTDOWN);
    /* fault: a reset only when asked and on a rising edge; never from fault reaction */
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_FAULT, CRANE_CIA402_WANT_ENABLED, false, 0U), 0U);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_FAULT, CRANE_CIA402_WANT_ENABLED, true, 0U),
                     CRANE_CIA402_CW_FAULT_RESET);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_FAULT, CRANE_CIA402_WANT_ENABLED, true, 0x80U), 0U);
    assert_int_equal(crane_cia402_controlword(CRANE_CIA402_FAULT_REACTION, CRANE_CIA402_WANT_ENABLED, true, 0U), 0U);
    for (uint32_t s = 0U; s <= (uint32_t)CRANE_CIA402_FAULT; s++) {
        assert_false(crane_cia402_reached((crane_cia402_state_t)s, (crane_cia402_want_t)7));
    }
}

static void test_want_of_the_outputs(void **state)
{
    (void)state;
    crane_program_outputs_t o;
    (void)memset(&o, 0, sizeof(o));
    assert_int_equal(crane_cia402_want_of(NULL, false), CRANE_CIA402_WANT_READY);
    o.mode = CRANE_WIRE_MODE_DISABLED;
    assert_int_equal(crane_cia402_want_of(&o, false), CRANE_CIA402_WANT_READY);
    o.mode = CRANE_WIRE_MODE_MANUAL; /* WAIT_HANDOVER's hold: switched on, one command from enabled */
    assert_int_equal(crane_cia402_want_of(&o, true), CRANE_CIA402_WANT_SWITCHED_ON);
    o.mode = CRANE_WIRE_MODE_AUTOMATIC;
    o.enable = true;
    o.brake_release = true;
    o.hoist_mode = CRANE_WIRE_HOIST_LENGTH;
    assert_int_equal(crane_cia402_want_of(&o, false), CRANE_CIA402_WANT_ENABLED);
    assert_int_equal(crane_cia402_want_of(&o, true), CRANE_CIA402_WANT_ENABLED);
    o.hoist_mode = CRANE_WIRE_HOIST_SPEED; /* the SAFE_STOP ramp */
    assert_int_equal(crane_cia402_want_of(&o, true), CRANE_CIA402_WANT_QUICK_STOP);
    assert_int_equal(crane_cia402_want_of(&o, false), CRANE_CIA402_WANT_ENABLED);
    o.hoist_mode = CRANE_WIRE_HOIST_HOLD;
    assert_int_equal(crane_cia402_want_of(&o, true), CRANE_CIA402_WANT_SWITCHED_ON);
    o.brake_release = false;
    assert_int_equal(crane_cia402_want_of(&o, false), CRANE_CIA402_WANT_SWITCHED_ON);
}

static void test_bounded_wait(void **state)
{
    (void)state;
    crane_cia402_drive_t d;
    uint16_t cw = 0U;
    (void)memset(&d, 0, sizeof(d));
    assert_int_equal(crane_cia402_drive_step(NULL, CRANE_CIA402_WANT_READY, false, 3U, &cw), CRANE_RT_E_NULL);
    assert_int_equal(crane_cia402_drive_step(&d, CRANE_CIA402_WANT_READY, false, 3U, NULL), CRANE_RT_E_NULL);
    assert_int_equal(crane_cia402_drive_step(&d, CRANE_CIA402_WANT_READY, false, 0U, &cw), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_cia402_drive_status(NULL, 0U), CRANE_RT_E_NULL);
    /* no statusword yet: taken as switch on disabled, the wait counts; exactly `bound` scans are allowed */
    for (uint32_t k = 0U; k < 3U; k++) {
        assert_int_equal(crane_cia402_drive_step(&d, CRANE_CIA402_WANT_SWITCHED_ON, false, 3U, &cw), CRANE_RT_OK);
        assert_int_equal(cw, CRANE_CIA402_CW_SHUTDOWN);
        assert_false(d.timed_out);
    }
    assert_int_equal(crane_cia402_drive_step(&d, CRANE_CIA402_WANT_SWITCHED_ON, false, 3U, &cw), CRANE_RT_OK);
    assert_true(d.timed_out);
    /* the state shows: cleared */
    assert_int_equal(crane_cia402_drive_status(&d, 0x0233U), CRANE_RT_OK);
    assert_int_equal(crane_cia402_drive_step(&d, CRANE_CIA402_WANT_SWITCHED_ON, false, 3U, &cw), CRANE_RT_OK);
    assert_false(d.timed_out);
    assert_int_equal(d.waiting, 0U);
    assert_int_equal(cw, CRANE_CIA402_CW_SWITCH_ON);
    /* a new want restarts the count */
    assert_int_equal(crane_cia402_drive_step(&d, CRANE_CIA402_WANT_ENABLED, false, 1U, &cw), CRANE_RT_OK);
    assert_int_equal(cw, CRANE_CIA402_CW_ENABLE_OPERATION);
    assert_int_equal(d.waiting, 1U);
    assert_false(d.timed_out);
    assert_int_equal(crane_cia402_drive_step(&d, CRANE_CIA402_WANT_ENABLED, false, 1U, &cw), CRANE_RT_OK);
    assert_true(d.timed_out);
}

/* ---- conversion ------------------------------------------------------------------------------- */
static void test_per_mille_conversion(void **state)
{
    (void)state;
    crane_cia402_scale_t s;
    int16_t pm = 0;
    const double ratio = 16.0 / 0.4; /* crane.ini's trolley: gear 16, wheel radius 0.4 m */
    assert_int_equal(crane_cia402_scale_init(NULL, 1.0, 1.0, 1U), CRANE_RT_E_NULL);
    assert_int_equal(crane_cia402_scale_init(&s, 0.0, 1.0, 1U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_cia402_scale_init(&s, NAN, 1.0, 1U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_cia402_scale_init(&s, 1.0, -1.0, 1U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_cia402_scale_init(&s, 1.0, INFINITY, 1U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_cia402_scale_init(&s, 1.0, 1.0, 0U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_cia402_scale_init(&s, 1.0, 1.0, 32768U), CRANE_RT_E_CONFIG); /* beyond INT16 */
    assert_int_equal(crane_cia402_scale_init(&s, ratio, 750.0, 2500U), CRANE_RT_OK);
    const double step = 750.0 * ratio / 1000.0; /* one per-mille of rated torque, as a force */
    assert_int_equal(crane_cia402_per_mille(NULL, 0.0, &pm), CRANE_RT_E_NULL);
    assert_int_equal(crane_cia402_per_mille(&s, 0.0, NULL), CRANE_RT_E_NULL);
    /* every effort within the limit: rounded to the nearest step, the inverse within half a step */
    for (double f = -2500.0 * step; f <= 2500.0 * step; f += 0.37 * step) {
        assert_int_equal(crane_cia402_per_mille(&s, f, &pm), CRANE_RT_OK);
        assert_true(fabs(crane_cia402_effort(&s, pm) - f) <= (0.5 * step) + 1e-9);
    }
    assert_int_equal(crane_cia402_per_mille(&s, 2500.0 * step, &pm), CRANE_RT_OK);
    assert_int_equal(pm, 2500);
    assert_int_equal(crane_cia402_per_mille(&s, -2500.0 * step, &pm), CRANE_RT_OK);
    assert_int_equal(pm, -2500);
    pm = 7;
    assert_int_equal(crane_cia402_per_mille(&s, 2500.6 * step, &pm), CRANE_RT_E_RANGE); /* never clamped */
    assert_int_equal(crane_cia402_per_mille(&s, -2500.6 * step, &pm), CRANE_RT_E_RANGE);
    assert_int_equal(crane_cia402_per_mille(&s, NAN, &pm), CRANE_RT_E_RANGE);
    assert_int_equal(crane_cia402_per_mille(&s, INFINITY, &pm), CRANE_RT_E_RANGE);
    assert_int_equal(pm, 7);
    /* INT16 as the outer limit */
    assert_int_equal(crane_cia402_scale_init(&s, 1.0, 1.0, 32767U), CRANE_RT_OK);
    assert_int_equal(crane_cia402_per_mille(&s, 32.767, &pm), CRANE_RT_OK);
    assert_int_equal(pm, 32767);
    assert_int_equal(crane_cia402_per_mille(&s, 32.768, &pm), CRANE_RT_E_RANGE);
    assert_true(crane_cia402_effort(NULL, 5) == 0.0);
}

/* ---- on the wire ------------------------------------------------------------------------------ */
static crane_cia402_scale_t SCALES[CRANE_AXIS_COUNT];

static void open_bridge(void)
{
    crane_can_filter_t filters[8];
    uint32_t n = 0U;
    (void)memset(SCALES, 0, sizeof(SCALES));
    assert_int_equal(crane_cia402_scale_init(&SCALES[CRANE_AXIS_TROLLEY], 40.0, 750.0, 2500U), CRANE_RT_OK);
    assert_int_equal(crane_canmap_filters(&crane_rt_machine_bridge, filters, 8U, &n), CRANE_RT_OK);
    assert_int_equal(crane_can_port_open_memory(&port, filters, n), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_init(&map, &port, &crane_rt_machine_bridge, 10U), CRANE_RT_OK);
    assert_int_equal(crane_canmap_set_cia402(&map, true, SCALES, 4U, 2U), CRANE_RT_OK);
}

static void inject(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = id;
    f.dlc = dlc;
    (void)memcpy(f.data, data, dlc);
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 0U), CRANE_CAN_OK);
}

static uint32_t take_all(crane_can_frame_t *out, uint32_t cap)
{
    uint32_t n = 0U;
    while ((n < cap) && (crane_can_port_mem_take_tx(&port, &out[n]) == CRANE_CAN_OK)) {
        n++;
    }
    return n;
}

static const crane_can_frame_t *find(const crane_can_frame_t *fs, uint32_t n, uint32_t id)
{
    const crane_can_frame_t *hit = NULL;
    for (uint32_t i = 0U; i < n; i++) {
        if (fs[i].id == id) {
            hit = &fs[i];
        }
    }
    return hit;
}

static void outputs_enabled(crane_program_outputs_t *o, double force, double length, double speed)
{
    (void)memset(o, 0, sizeof(*o));
    o->mode = CRANE_WIRE_MODE_AUTOMATIC;
    o->enable = true;
    o->brake_release = true;
    o->effort[CRANE_AXIS_TROLLEY] = force;
    o->hoist_mode = CRANE_WIRE_HOIST_LENGTH;
    o->hoist_length = length;
    o->hoist_speed = speed;
}

static int32_t le32(const uint8_t *p)
{
    return (int32_t)((uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24));
}

static void test_set_cia402_arguments(void **state)
{
    (void)state;
    open_bridge();
    crane_cia402_scale_t bad[CRANE_AXIS_COUNT];
    (void)memset(bad, 0, sizeof(bad));
    assert_int_equal(crane_canmap_set_cia402(NULL, true, SCALES, 1U, 1U), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_set_cia402(&map, true, NULL, 1U, 1U), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_set_cia402(&map, true, SCALES, 0U, 1U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_canmap_set_cia402(&map, true, SCALES, 1U, 0U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_canmap_set_cia402(&map, true, bad, 1U, 1U), CRANE_RT_E_CONFIG); /* the trolley has none */
    assert_null(crane_canmap_cia402_news(NULL));
    assert_null(crane_canmap_cia402_news(&map)); /* nothing refused */
    char text[8];
    assert_int_equal(crane_canmap_cia402_refusal(NULL, text, 8U), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_cia402_refusal(&map, NULL, 8U), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_cia402_refusal(&map, text, 0U), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_cia402_refusal(&map, text, 8U), -1);
    assert_string_equal(text, "");
    (void)crane_can_port_close(&port);
}

static void test_rpdos_replace_the_command_frame(void **state)
{
    (void)state;
    open_bridge();
    crane_program_outputs_t o;
    crane_can_frame_t fs[16];
    const double step = 750.0 * 40.0 / 1000.0;
    outputs_enabled(&o, -1234.4 * step, 17.5, -0.25);
    assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
    const uint32_t n = take_all(fs, 16U);
    assert_null(find(fs, n, 0x181U));
    assert_null(find(fs, n, 0x203U));
    const crane_can_frame_t *t = find(fs, n, 0x202U);
    const crane_can_frame_t *h = find(fs, n, 0x205U);
    const crane_can_frame_t *v = find(fs, n, 0x305U);
    assert_non_null(t);
    assert_non_null(h);
    assert_non_null(v);
    assert_non_null(find(fs, n, 0x080U)); /* SYNC */
    /* trolley: no statusword yet, so shutdown first; CST; -1234 per-mille */
    assert_int_equal(t->dlc, 5U);
    assert_int_equal(t->data[0] | (t->data[1] << 8), CRANE_CIA402_CW_SHUTDOWN);
    assert_int_equal((int8_t)t->data[2], 10);
    assert_int_equal((int16_t)(uint16_t)(t->data[3] | (t->data[4] << 8)), -1234);
    /* hoist: CSP, rope length in um, the speed feed-forward in um/s */
    assert_int_equal(h->dlc, 7U);
    assert_int_equal((int8_t)h->data[2], 8);
    assert_int_equal(le32(&h->data[3]), 17500000);
    assert_int_equal(v->dlc, 4U);
    assert_int_equal(le32(&v->data[0]), -250000);
    /* an effort beyond max torque: refused and counted, never clamped */
    const uint64_t errs = map.counters.tx_errors;
    outputs_enabled(&o, 2501.0 * step, 17.5, 0.0);
    assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_E_IO);
    assert_int_equal(map.counters.tx_errors, errs + 1U);
    const uint32_t n2 = take_all(fs, 16U);
    assert_null(find(fs, n2, 0x202U));
    assert_non_null(find(fs, n2, 0x205U));
    (void)crane_can_port_close(&port);
}

static void test_tpdos_into_inputs_and_the_enable_sequence(void **state)
{
    (void)state;
    open_bridge();
    crane_program_outputs_t o;
    crane_program_inputs_t in;
    crane_can_frame_t fs[16];
    /* motion: position 12.345678 m, velocity -0.5 m/s (um, um/s) */
    const uint8_t motion[8] = {0x4EU, 0x61U, 0xBCU, 0x00U, 0xE0U, 0x5EU, 0xF8U, 0xFFU};
    const uint8_t status_ready[7] = {0x31U, 0x02U, 10U, 0U, 0U, 0U, 0U};
    inject(0x182U, 8U, motion);
    inject(0x282U, 7U, status_ready);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
    assert_true(in.axis[CRANE_AXIS_TROLLEY].valid);
    assert_true(fabs(in.axis[CRANE_AXIS_TROLLEY].position - 12.345678) < 1e-9);
    assert_true(fabs(in.axis[CRANE_AXIS_TROLLEY].velocity + 0.5) < 1e-9);
    assert_true(in.node[CRANE_AXIS_TROLLEY].received);
    assert_int_equal(in.node[CRANE_AXIS_TROLLEY].status_word, 0x0231U);
    assert_false(in.node[CRANE_AXIS_TROLLEY].cia402_timeout);
    /* ready to switch on -> switch on, then (switched on) enable operation */
    outputs_enabled(&o, 0.0, 17.0, 0.0);
    assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
    uint32_t n = take_all(fs, 16U);
    assert_int_equal(find(fs, n, 0x202U)->data[0], CRANE_CIA402_CW_SWITCH_ON);
    const uint8_t status_on[7] = {0x33U, 0x02U, 10U, 0U, 0U, 0U, 0U};
    inject(0x282U, 7U, status_on);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
    assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
    n = take_all(fs, 16U);
    assert_int_equal(find(fs, n, 0x202U)->data[0], CRANE_CIA402_CW_ENABLE_OPERATION);
    /* operation enabled never shown: after the bound (2 scans) the refusal names node 2 and its statusword */
    for (uint32_t k = 0U; k < 2U; k++) {
        assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
        (void)take_all(fs, 16U);
    }
    char why[128];
    assert_int_equal(crane_canmap_cia402_refusal(&map, why, (uint32_t)sizeof(why)), (int32_t)CRANE_AXIS_TROLLEY);
    assert_string_equal(why, "CiA 402: node 2 (trolley) statusword 0x0233 (switched on): not operation enabled after 2 scans");
    char shorter[10];
    assert_int_equal(crane_canmap_cia402_refusal(&map, shorter, (uint32_t)sizeof(shorter)), (int32_t)CRANE_AXIS_TROLLEY);
    assert_int_equal(strlen(shorter), sizeof(shorter) - 1U); /* bounded */
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
    assert_true(in.node[CRANE_AXIS_TROLLEY].cia402_timeout);
    /* the executive's log: once per refusal */
    assert_string_equal(crane_canmap_cia402_news(&map), why);
    assert_null(crane_canmap_cia402_news(&map));
    /* native again: nothing of the profile is sent, the Command frame is */
    assert_int_equal(crane_canmap_set_cia402(&map, false, NULL, 0U, 0U), CRANE_RT_OK);
    assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
    const uint32_t n3 = take_all(fs, 16U);
    assert_non_null(find(fs, n3, 0x181U));
    assert_null(find(fs, n3, 0x305U));
    (void)crane_can_port_close(&port);
}

static void test_hoist_never_seen_and_bad_frames(void **state)
{
    (void)state;
    open_bridge();
    crane_program_outputs_t o;
    crane_program_inputs_t in;
    crane_can_frame_t fs[16];
    (void)memset(&o, 0, sizeof(o));
    o.mode = CRANE_WIRE_MODE_MANUAL; /* held: switched on wanted, bound 4 scans */
    for (uint32_t k = 0U; k < 5U; k++) {
        assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
        (void)take_all(fs, 16U);
    }
    char why[128];
    /* every drive timed out; the first one is named */
    assert_int_equal(crane_canmap_cia402_refusal(&map, why, (uint32_t)sizeof(why)), (int32_t)CRANE_AXIS_TROLLEY);
    assert_string_equal(why, "CiA 402: node 2 (trolley) statusword never received: not switched on after 4 scans");
    const uint8_t status_on[7] = {0x33U, 0x02U, 10U, 0U, 0U, 0U, 0U};
    inject(0x282U, 7U, status_on);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
    (void)take_all(fs, 16U);
    assert_int_equal(crane_canmap_cia402_refusal(&map, why, (uint32_t)sizeof(why)), (int32_t)CRANE_AXIS_HOIST);
    assert_string_equal(why, "CiA 402: node 5 (hoist) statusword never received: not switched on after 4 scans");
    /* wrong length and out of range: rejected, but a motion frame still counts as arrived */
    const uint64_t rej = map.counters.rx_rejected;
    const uint8_t motion_bad_len[7] = {0};
    const uint8_t motion_neg_length[8] = {0xFFU, 0xFFU, 0xFFU, 0xFFU, 0U, 0U, 0U, 0U}; /* -1 um of rope */
    inject(0x185U, 7U, motion_bad_len);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_true(crane_canmap_feedback_complete(&map) == false); /* trolley, rope sensor still missing */
    inject(0x185U, 8U, motion_neg_length);
    const uint8_t slew[8] = {0};
    inject(0x183U, 8U, slew); /* a harbour drive on the bridge: ignored */
    const uint64_t ign = map.counters.rx_ignored;
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_int_equal(map.counters.rx_rejected, rej + 2U);
    assert_int_equal(map.counters.rx_ignored, ign + 1U);
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
    assert_false(in.axis[CRANE_AXIS_HOIST].valid);
    (void)crane_can_port_close(&port);
}

/* The quick stop of the hoist and the SAFE_STOP's drive fault on a refusal. */
static void test_quick_stop_and_supervision(void **state)
{
    (void)state;
    open_bridge();
    crane_program_outputs_t o;
    crane_can_frame_t fs[16];
    const uint8_t enabled[7] = {0x37U, 0x02U, 8U, 0U, 0U, 0U, 0U};
    inject(0x285U, 7U, enabled);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    outputs_enabled(&o, 0.0, 20.0, 0.4);
    o.hoist_mode = CRANE_WIRE_HOIST_SPEED;
    assert_int_equal(crane_canmap_write(&map, &o), CRANE_RT_OK);
    const uint32_t n = take_all(fs, 16U);
    assert_int_equal(find(fs, n, 0x205U)->data[0], CRANE_CIA402_CW_QUICK_STOP);
    assert_int_equal(le32(&find(fs, n, 0x305U)->data[0]), 0); /* no feed-forward outside operation */
    (void)crane_can_port_close(&port);

    static crane_program_config_t cfg;
    crane_rt_supervision_t sv;
    crane_program_inputs_t pin;
    int32_t detail = 0;
    (void)memset(&cfg, 0, sizeof(cfg));
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&pin, 0, sizeof(pin));
    cfg.feedback_timeout_cycles = 3U;
    cfg.status_timeout_cycles = 10U;
    cfg.heartbeat_timeout_cycles = 5U;
    for (uint32_t a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        pin.axis[a].valid = true;
        pin.node[a].received = true;
        pin.node[a].heartbeat = true;
        pin.node[a].nmt_state = 5U;
    }
    assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail), CRANE_CAUSE_NONE);
    pin.node[CRANE_AXIS_TROLLEY].cia402_timeout = true;
    assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail), CRANE_CAUSE_DRIVE_FAULT);
    assert_int_equal(detail, CRANE_AXIS_TROLLEY);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_states_by_mask_whatever_the_other_bits),
        cmocka_unit_test(test_controlword_reaches_every_want_from_every_state),
        cmocka_unit_test(test_controlword_values),
        cmocka_unit_test(test_want_of_the_outputs),
        cmocka_unit_test(test_bounded_wait),
        cmocka_unit_test(test_per_mille_conversion),
        cmocka_unit_test(test_set_cia402_arguments),
        cmocka_unit_test(test_rpdos_replace_the_command_frame),
        cmocka_unit_test(test_tpdos_into_inputs_and_the_enable_sequence),
        cmocka_unit_test(test_hoist_never_seen_and_bad_frames),
        cmocka_unit_test(test_quick_stop_and_supervision),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
