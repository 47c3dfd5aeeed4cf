/* What gen_can.py derives from crane.dbc, checked through the public API: the runtime's wire
 * limits are exactly the codec's ranges, the node IDs are the ones in the identifiers, the
 * signal table and the by-list codec agree with the typed one, and can/'s status codes stay
 * in their own range. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/codec.h"
#include "cranecan/wire_gen.h"
#include "craneruntime/wire_limits.h"

/* config/crane.ini's drive limits, as a compile-time-known configuration maximum would be
 * checked (the negative case is wire_cfg_exceeds.c) */
CRANE_WIRE_ASSERT_CFG_MAX(60000.0, CRANE_WIRE_FORCE_MAX);
CRANE_WIRE_ASSERT_CFG_MAX(14.0e6, CRANE_WIRE_TORQUE_MAX);
CRANE_WIRE_ASSERT_CFG_MAX(2.0, CRANE_WIRE_HOIST_SPEED_MAX);

/* encode one setpoint signal at v through the typed encoder */
static int32_t encode_at(crane_msg_t msg, double v)
{
    crane_tx_t tx;
    crane_can_frame_t f;
    (void)crane_tx_init(&tx);
    int32_t rc = CRANE_CAN_ERR_ARG;
    if (msg == CRANE_MSG_TROLLEY_SETPOINT) {
        const crane_trolley_setpoint_t t = { v };
        rc = crane_encode_trolley_setpoint(&tx, &t, &f);
    } else {
        const crane_torque_setpoint_t t = { v };
        rc = crane_encode_torque_setpoint(&tx, msg, &t, &f);
    }
    return rc;
}

static int32_t encode_hoist(double length, double speed)
{
    crane_tx_t tx;
    crane_can_frame_t f;
    (void)crane_tx_init(&tx);
    const crane_hoist_setpoint_t h = { CRANE_HOIST_SPEED, length, speed };
    return crane_encode_hoist_setpoint(&tx, &h, &f);
}

static void test_wire_limits_are_the_codec_ranges(void **state)
{
    (void)state;
    const struct { crane_msg_t msg; double lo, hi; } sp[] = {
        { CRANE_MSG_TROLLEY_SETPOINT, CRANE_WIRE_FORCE_MIN, CRANE_WIRE_FORCE_MAX },
        { CRANE_MSG_SLEW_SETPOINT, CRANE_WIRE_TORQUE_MIN, CRANE_WIRE_TORQUE_MAX },
        { CRANE_MSG_LUFF_SETPOINT, CRANE_WIRE_TORQUE_MIN, CRANE_WIRE_TORQUE_MAX },
    };
    for (size_t k = 0U; k < (sizeof(sp) / sizeof(sp[0])); k++) {
        assert_int_equal(encode_at(sp[k].msg, sp[k].hi), CRANE_CAN_OK);
        assert_int_equal(encode_at(sp[k].msg, sp[k].lo), CRANE_CAN_OK);
        assert_int_equal(encode_at(sp[k].msg, nextafter(sp[k].hi, INFINITY)), CRANE_CAN_ERR_RANGE);
        assert_int_equal(encode_at(sp[k].msg, nextafter(sp[k].lo, -INFINITY)), CRANE_CAN_ERR_RANGE);
    }
    assert_int_equal(encode_hoist(CRANE_WIRE_HOIST_LENGTH_MAX, CRANE_WIRE_HOIST_SPEED_MAX), CRANE_CAN_OK);
    assert_int_equal(encode_hoist(CRANE_WIRE_HOIST_LENGTH_MIN, CRANE_WIRE_HOIST_SPEED_MIN), CRANE_CAN_OK);
    assert_int_equal(encode_hoist(nextafter(CRANE_WIRE_HOIST_LENGTH_MAX, INFINITY), 0.0), CRANE_CAN_ERR_RANGE);
    assert_int_equal(encode_hoist(nextafter(CRANE_WIRE_HOIST_LENGTH_MIN, -INFINITY), 0.0), CRANE_CAN_ERR_RANGE);
    assert_int_equal(encode_hoist(1.0, nextafter(CRANE_WIRE_HOIST_SPEED_MAX, INFINITY)), CRANE_CAN_ERR_RANGE);
    assert_int_equal(encode_hoist(1.0, nextafter(CRANE_WIRE_HOIST_SPEED_MIN, -INFINITY)), CRANE_CAN_ERR_RANGE);
    /* and the runtime's view of the value tables is the codec's */
    assert_int_equal(CRANE_WIRE_MODE_AUTOMATIC, CRANE_MODE_AUTOMATIC);
    assert_int_equal(CRANE_WIRE_HOIST_LENGTH, CRANE_HOIST_LENGTH);
}

static void test_node_ids_are_those_of_the_identifiers(void **state)
{
    (void)state;
    /* CANopen predefined connection set: heartbeat 0x700 + node, sent by that node */
    const struct { const char *sender; uint32_t node; } nodes[] = {
        { "CTRL", CRANE_NODE_CTRL }, { "TROLLEY", CRANE_NODE_TROLLEY }, { "SLEW", CRANE_NODE_SLEW },
        { "LUFF", CRANE_NODE_LUFF }, { "HOIST", CRANE_NODE_HOIST }, { "ROPESENS", CRANE_NODE_ROPESENS },
        { "OPPANEL", CRANE_NODE_OPPANEL },
    };
    for (size_t k = 0U; k < (sizeof(nodes) / sizeof(nodes[0])); k++) {
        crane_msg_t m = CRANE_MSG_COUNT;
        assert_int_equal(crane_catalogue_find(0x700U + nodes[k].node, &m), CRANE_CAN_OK);
        assert_string_equal(crane_catalogue[m].sender, nodes[k].sender);
        assert_int_equal(crane_catalogue_find(0x080U + nodes[k].node, &m), CRANE_CAN_OK); /* EMCY */
        assert_string_equal(crane_catalogue[m].sender, nodes[k].sender);
    }
}

static void test_by_list_codec_equals_the_typed_one(void **state)
{
    (void)state;
    uint32_t total = 0U;
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        const crane_msg_info_t *m = &crane_catalogue[i];
        assert_int_equal(m->first_signal, total);
        total += m->n_signals;
        for (uint32_t k = 0U; k < m->n_signals; k++) {
            assert_int_equal(crane_catalogue_signals[m->first_signal + k].msg, (crane_msg_t)i);
        }
    }
    assert_int_equal(total, CRANE_CATALOGUE_SIGNAL_COUNT);

    crane_tx_t a, b;
    crane_rx_t rx;
    (void)crane_tx_init(&a);
    (void)crane_tx_init(&b);
    (void)crane_rx_init(&rx, NULL);
    crane_can_frame_t fa, fb;
    const double fb_vals[2] = { 12.5, -0.25 };
    const crane_axis_feedback_t typed = { 12.5, -0.25 };
    assert_int_equal(crane_encode_values(&a, CRANE_MSG_HOIST_FEEDBACK, fb_vals, 2U, &fa), CRANE_CAN_OK);
    assert_int_equal(crane_encode_axis_feedback(&b, CRANE_MSG_HOIST_FEEDBACK, &typed, &fb), CRANE_CAN_OK);
    assert_memory_equal(&fa, &fb, sizeof(fa));
    crane_decoded_t d;
    double back[2];
    assert_int_equal(crane_decode_any(&rx, &fa, &d), CRANE_CAN_OK);
    assert_int_equal(crane_decoded_values(&d, back, 2U), CRANE_CAN_OK);
    assert_true(fabs(back[0] - 12.5) <= 0.5e-6 && fabs(back[1] + 0.25) <= 0.5e-6);
    /* wrong count, a value beyond the C type (never a wrapped frame), NaN */
    assert_int_equal(crane_encode_values(&a, CRANE_MSG_HOIST_FEEDBACK, fb_vals, 1U, &fa), CRANE_CAN_ERR_ARG);
    const double sync_big = 300.0;
    assert_int_equal(crane_encode_values(&a, CRANE_MSG_SYNC, &sync_big, 1U, &fa), CRANE_CAN_ERR_RANGE);
    assert_string_equal(a.bad_signal, "Sync.SyncCounter");
    const double nmt_nan = NAN;
    assert_int_equal(crane_encode_values(&a, CRANE_MSG_HEARTBEAT_LUFF, &nmt_nan, 1U, &fa), CRANE_CAN_ERR_RANGE);
    assert_string_equal(a.bad_signal, "Heartbeat.NmtState");
}

static void test_status_codes_have_their_own_range(void **state)
{
    (void)state;
    /* lib/ and the runtime use -1..-99: no can/ code there */
    for (int32_t c = -99; c <= -1; c++) {
        assert_string_equal(crane_can_strerror(c), "unknown");
    }
    uint32_t named = 0U;
    for (int32_t c = CRANE_CAN_STATUS_LAST; c <= CRANE_CAN_STATUS_FIRST; c++) {
        const char *n = crane_can_strerror(c);
        if (strcmp(n, "unknown") != 0) {
            assert_memory_equal(n, "CRANE_CAN_ERR_", 14U);
            named++;
        }
    }
    assert_true(named >= 16U);
    assert_true((CRANE_CAN_ERR_NULL <= CRANE_CAN_STATUS_FIRST) && (CRANE_CAN_ERR_IFNAME >= CRANE_CAN_STATUS_LAST));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wire_limits_are_the_codec_ranges),
        cmocka_unit_test(test_node_ids_are_those_of_the_identifiers),
        cmocka_unit_test(test_by_list_codec_equals_the_typed_one),
        cmocka_unit_test(test_status_codes_have_their_own_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
