/* Codec: catalogue facts, round trips within half a step, range errors naming
 * the signal, and every rejection reason counted. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/codec.h"

/* Steps (DBC scale) of the physical signals, restated here on purpose: a change
 * of resolution in the DBC must be a deliberate change of this test too. */
#define STEP_FORCE   (0.1)
#define STEP_TORQUE  (1.0)
#define STEP_HOIST_SP (1e-5)
#define STEP_POS     (1e-6)
#define STEP_ANGLE   (1e-7)
#define STEP_RATE    (1e-6)

static crane_tx_t tx;
static crane_rx_t rx;

static int setup(void **state)
{
    (void)state;
    assert_int_equal(crane_tx_init(&tx), CRANE_CAN_OK);
    assert_int_equal(crane_rx_init(&rx, NULL), CRANE_CAN_OK);
    return 0;
}

static double urand(double lo, double hi)
{
    return lo + ((hi - lo) * ((double)rand() / (double)RAND_MAX));
}

static void test_catalogue_follows_canopen(void **state)
{
    (void)state;
    struct { crane_msg_t m; uint32_t id; bool e2e; } want[] = {
        { CRANE_MSG_SYNC, 0x080U, false },
        { CRANE_MSG_EMCY_CTRL, 0x080U + CRANE_NODE_CTRL, false },
        { CRANE_MSG_EMCY_ROPE_SENS, 0x080U + CRANE_NODE_ROPESENS, false },
        { CRANE_MSG_COMMAND, 0x180U + CRANE_NODE_CTRL, true },
        { CRANE_MSG_TROLLEY_FEEDBACK, 0x180U + CRANE_NODE_TROLLEY, true },
        { CRANE_MSG_SLEW_FEEDBACK, 0x180U + CRANE_NODE_SLEW, true },
        { CRANE_MSG_LUFF_FEEDBACK, 0x180U + CRANE_NODE_LUFF, true },
        { CRANE_MSG_HOIST_FEEDBACK, 0x180U + CRANE_NODE_HOIST, true },
        { CRANE_MSG_ROPE_ANGLE, 0x180U + CRANE_NODE_ROPESENS, true },
        { CRANE_MSG_TROLLEY_SETPOINT, 0x200U + CRANE_NODE_TROLLEY, true },
        { CRANE_MSG_SLEW_SETPOINT, 0x200U + CRANE_NODE_SLEW, true },
        { CRANE_MSG_LUFF_SETPOINT, 0x200U + CRANE_NODE_LUFF, true },
        { CRANE_MSG_HOIST_SETPOINT, 0x200U + CRANE_NODE_HOIST, true },
        { CRANE_MSG_TROLLEY_STATUS, 0x280U + CRANE_NODE_TROLLEY, true },
        { CRANE_MSG_HOIST_STATUS, 0x280U + CRANE_NODE_HOIST, true },
        { CRANE_MSG_HEARTBEAT_CTRL, 0x700U + CRANE_NODE_CTRL, false },
        { CRANE_MSG_HEARTBEAT_ROPE_SENS, 0x700U + CRANE_NODE_ROPESENS, false },
    };
    for (size_t i = 0U; i < (sizeof(want) / sizeof(want[0])); i++) {
        const crane_msg_info_t *info = crane_catalogue_info(want[i].m);
        assert_non_null(info);
        assert_int_equal(info->id, want[i].id);
        assert_int_equal(info->e2e, want[i].e2e);
        crane_msg_t found = CRANE_MSG_COUNT;
        assert_int_equal(crane_catalogue_find(want[i].id, &found), CRANE_CAN_OK);
        assert_int_equal(found, want[i].m);
        if (info->e2e) {
            assert_int_equal(info->dlc, 8U);
        }
    }
    /* Data IDs of protected messages are unique and non-zero. */
    for (int i = 0; i < (int)CRANE_MSG_COUNT; i++) {
        for (int j = i + 1; j < (int)CRANE_MSG_COUNT; j++) {
            assert_true(crane_catalogue[i].id < crane_catalogue[j].id);
            if (crane_catalogue[i].e2e && crane_catalogue[j].e2e) {
                assert_int_not_equal(crane_catalogue[i].data_id, crane_catalogue[j].data_id);
            }
        }
    }
    crane_msg_t m = CRANE_MSG_COUNT;
    assert_int_equal(crane_catalogue_find(0x123U, &m), CRANE_CAN_ERR_UNKNOWN_ID);
    assert_int_equal(crane_catalogue_find(0x7FFU, &m), CRANE_CAN_ERR_UNKNOWN_ID);
    assert_int_equal(crane_catalogue_find(0x000U, &m), CRANE_CAN_ERR_UNKNOWN_ID);
    assert_int_equal(crane_catalogue_find(0x080U, NULL), CRANE_CAN_ERR_NULL);
    assert_null(crane_catalogue_info(CRANE_MSG_COUNT));
}

static void test_roundtrip_trolley_setpoint(void **state)
{
    (void)state;
    const double fixed[] = { -200000.0, 200000.0, 0.0, 0.05, -0.05, 0.049999, 12345.67 };
    for (int i = 0; i < 2000; i++) {
        const double v = (i < 7) ? fixed[i] : urand(-200000.0, 200000.0);
        crane_trolley_setpoint_t in = { v };
        crane_trolley_setpoint_t out = { -1.0 };
        crane_can_frame_t f;
        assert_int_equal(crane_encode_trolley_setpoint(&tx, &in, &f), CRANE_CAN_OK);
        assert_int_equal(f.id, 0x202U);
        assert_int_equal(f.dlc, 8U);
        assert_int_equal(f.data[1] & 0x0FU, (unsigned)i % CRANE_E2E_COUNTER_MODULO);
        assert_int_equal(crane_decode_trolley_setpoint(&rx, &f, &out), CRANE_CAN_OK);
        assert_true(fabs(out.force_n - v) <= (STEP_FORCE / 2.0) + 1e-9);
    }
    assert_int_equal(rx.counters.accepted, 2000U);
    assert_int_equal(rx.counters.lost, 0U);
}

static void test_roundtrip_all(void **state)
{
    (void)state;
    for (int i = 0; i < 500; i++) {
        crane_can_frame_t f;
        crane_msg_t m = CRANE_MSG_COUNT;
        crane_torque_setpoint_t ts = { urand(-2e7, 2e7) }, tso;
        const crane_msg_t tmsg = ((i % 2) == 0) ? CRANE_MSG_SLEW_SETPOINT : CRANE_MSG_LUFF_SETPOINT;
        assert_int_equal(crane_encode_torque_setpoint(&tx, tmsg, &ts, &f), CRANE_CAN_OK);
        assert_int_equal(crane_decode_torque_setpoint(&rx, &f, &m, &tso), CRANE_CAN_OK);
        assert_int_equal(m, tmsg);
        assert_true(fabs(tso.torque_nm - ts.torque_nm) <= STEP_TORQUE / 2.0 + 1e-9);

        crane_hoist_setpoint_t hs = { (uint8_t)(i % 3), urand(0.0, 60.0), urand(-5.0, 5.0) }, hso;
        assert_int_equal(crane_encode_hoist_setpoint(&tx, &hs, &f), CRANE_CAN_OK);
        assert_int_equal(crane_decode_hoist_setpoint(&rx, &f, &hso), CRANE_CAN_OK);
        assert_int_equal(hso.mode, hs.mode);
        assert_true(fabs(hso.length_m - hs.length_m) <= STEP_HOIST_SP / 2.0 + 1e-12);
        assert_true(fabs(hso.speed_mps - hs.speed_mps) <= STEP_HOIST_SP / 2.0 + 1e-12);

        const crane_msg_t fb[4] = { CRANE_MSG_TROLLEY_FEEDBACK, CRANE_MSG_SLEW_FEEDBACK, CRANE_MSG_LUFF_FEEDBACK,
                                    CRANE_MSG_HOIST_FEEDBACK };
        const double lo[4] = { -100.0, -7.0, -0.5, 0.0 }, hi[4] = { 100.0, 7.0, 2.0, 60.0 };
        const double vmax[4] = { 8.0, 2.0, 2.0, 8.0 };
        const double step[4] = { STEP_POS, STEP_ANGLE, STEP_ANGLE, STEP_POS };
        for (int k = 0; k < 4; k++) {
            crane_axis_feedback_t a = { urand(lo[k], hi[k]), urand(-vmax[k], vmax[k]) }, ao;
            assert_int_equal(crane_encode_axis_feedback(&tx, fb[k], &a, &f), CRANE_CAN_OK);
            assert_int_equal(crane_decode_axis_feedback(&rx, &f, &m, &ao), CRANE_CAN_OK);
            assert_int_equal(m, fb[k]);
            assert_true(fabs(ao.position - a.position) <= step[k] / 2.0 + 1e-12);
            assert_true(fabs(ao.velocity - a.velocity) <= STEP_RATE / 2.0 + 1e-12);
        }
        crane_rope_angle_t ra = { (i % 2) == 0, urand(-0.5, 0.5), urand(-0.5, 0.5) }, rao;
        assert_int_equal(crane_encode_rope_angle(&tx, &ra, &f), CRANE_CAN_OK);
        assert_int_equal(crane_decode_rope_angle(&rx, &f, &rao), CRANE_CAN_OK);
        assert_int_equal(rao.valid, ra.valid);
        assert_true(fabs(rao.angle_x_rad - ra.angle_x_rad) <= STEP_ANGLE / 2.0 + 1e-13);
        assert_true(fabs(rao.angle_y_rad - ra.angle_y_rad) <= STEP_ANGLE / 2.0 + 1e-13);

        crane_command_t c = { (uint8_t)(i % 4), (i % 2) == 0, (i % 3) == 0, (i % 5) == 0, (uint8_t)i,
                              (uint16_t)(i * 131) }, co;
        assert_int_equal(crane_encode_command(&tx, &c, &f), CRANE_CAN_OK);
        assert_int_equal(crane_decode_command(&rx, &f, &co), CRANE_CAN_OK);
        assert_int_equal(co.mode, c.mode);
        assert_int_equal(co.enable, c.enable);
        assert_int_equal(co.fault_reset, c.fault_reset);
        assert_int_equal(co.brake_release, c.brake_release);
        assert_int_equal(co.phase, c.phase);
        assert_int_equal(co.tick, c.tick);

        const crane_msg_t st[4] = { CRANE_MSG_TROLLEY_STATUS, CRANE_MSG_SLEW_STATUS, CRANE_MSG_LUFF_STATUS,
                                    CRANE_MSG_HOIST_STATUS };
        crane_drive_status_t ds = { (uint16_t)(i * 257), (int8_t)(i - 128), (uint16_t)(65535 - i) }, dso;
        assert_int_equal(crane_encode_drive_status(&tx, st[i % 4], &ds, &f), CRANE_CAN_OK);
        assert_int_equal(crane_decode_drive_status(&rx, &f, &m, &dso), CRANE_CAN_OK);
        assert_int_equal(m, st[i % 4]);
        assert_int_equal(dso.status_word, ds.status_word);
        assert_int_equal(dso.mode_display, ds.mode_display);
        assert_int_equal(dso.error_code, ds.error_code);
    }
    assert_int_equal(rx.counters.lost, 0U);
    assert_int_equal(rx.counters.wrong_sequence, 0U);
}

static void test_unprotected_messages(void **state)
{
    (void)state;
    crane_can_frame_t f;
    uint8_t u8 = 0U;
    crane_msg_t m = CRANE_MSG_COUNT;
    assert_int_equal(crane_encode_sync(17U, &f), CRANE_CAN_OK);
    assert_int_equal(f.id, 0x080U);
    assert_int_equal(f.dlc, 1U);
    assert_int_equal(f.data[0], 17U);
    assert_int_equal(crane_decode_sync(&rx, &f, &u8), CRANE_CAN_OK);
    assert_int_equal(u8, 17U);
    assert_int_equal(crane_encode_sync(0U, &f), CRANE_CAN_ERR_RANGE);
    assert_int_equal(crane_encode_sync(241U, &f), CRANE_CAN_ERR_RANGE);

    assert_int_equal(crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_HOIST, 5U, &f), CRANE_CAN_OK);
    assert_int_equal(f.id, 0x705U);
    assert_int_equal(f.dlc, 1U);
    assert_int_equal(f.data[0], 5U);
    assert_int_equal(crane_decode_heartbeat(&rx, &f, &m, &u8), CRANE_CAN_OK);
    assert_int_equal(m, CRANE_MSG_HEARTBEAT_HOIST);
    assert_int_equal(crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_HOIST, 128U, &f), CRANE_CAN_ERR_RANGE);
    assert_int_equal(crane_encode_heartbeat(CRANE_MSG_SYNC, 5U, &f), CRANE_CAN_ERR_WRONG_MESSAGE);

    crane_emcy_t e = { 0x8130U, 0x11U, 42U, 0xABCDEFU }, eo;
    assert_int_equal(crane_encode_emcy(CRANE_MSG_EMCY_LUFF, &e, &f), CRANE_CAN_OK);
    assert_int_equal(f.id, 0x084U);
    /* CiA 301 EMCY layout: error code little-endian in bytes 0..1, register in 2. */
    assert_int_equal(f.data[0], 0x30U);
    assert_int_equal(f.data[1], 0x81U);
    assert_int_equal(f.data[2], 0x11U);
    assert_int_equal(crane_decode_emcy(&rx, &f, &m, &eo), CRANE_CAN_OK);
    assert_int_equal(m, CRANE_MSG_EMCY_LUFF);
    assert_int_equal(eo.error_code, e.error_code);
    assert_int_equal(eo.error_register, e.error_register);
    assert_int_equal(eo.crane_fault, e.crane_fault);
    assert_int_equal(eo.detail, e.detail);
    e.detail = 0x1000000U;
    assert_int_equal(crane_encode_emcy(CRANE_MSG_EMCY_LUFF, &e, &f), CRANE_CAN_ERR_RANGE);
    assert_int_equal(crane_encode_emcy(CRANE_MSG_COMMAND, &e, &f), CRANE_CAN_ERR_WRONG_MESSAGE);
}

/* Out of range is an error naming the signal; the frame is not written and the
 * alive counter does not advance. */
static void expect_range(int32_t rc, const char *signal, const crane_can_frame_t *f)
{
    assert_int_equal(rc, CRANE_CAN_ERR_RANGE);
    assert_non_null(tx.bad_signal);
    assert_string_equal(tx.bad_signal, signal);
    assert_int_equal(f->id, 0xDEADU);
}

static void test_encode_range_errors(void **state)
{
    (void)state;
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = 0xDEADU;
    const double bad_force[] = { 200000.1, -200000.1, NAN, INFINITY, -INFINITY, 1e300 };
    for (size_t i = 0U; i < (sizeof(bad_force) / sizeof(bad_force[0])); i++) {
        crane_trolley_setpoint_t v = { bad_force[i] };
        expect_range(crane_encode_trolley_setpoint(&tx, &v, &f), "TrolleySetpoint.Force", &f);
    }
    crane_torque_setpoint_t t = { 20000001.0 }; /* just beyond the DBC range, +-20 MN m */
    expect_range(crane_encode_torque_setpoint(&tx, CRANE_MSG_SLEW_SETPOINT, &t, &f), "SlewSetpoint.Torque", &f);
    t.torque_nm = -20000001.0;
    expect_range(crane_encode_torque_setpoint(&tx, CRANE_MSG_LUFF_SETPOINT, &t, &f), "LuffSetpoint.Torque", &f);
    assert_int_equal(crane_encode_torque_setpoint(&tx, CRANE_MSG_HOIST_SETPOINT, &t, &f), CRANE_CAN_ERR_WRONG_MESSAGE);
    crane_hoist_setpoint_t h = { 3U, 1.0, 0.0 };
    expect_range(crane_encode_hoist_setpoint(&tx, &h, &f), "HoistSetpoint.Mode", &f);
    h.mode = 1U;
    h.length_m = -0.001;
    expect_range(crane_encode_hoist_setpoint(&tx, &h, &f), "HoistSetpoint.Length", &f);
    h.length_m = 60.001;
    expect_range(crane_encode_hoist_setpoint(&tx, &h, &f), "HoistSetpoint.Length", &f);
    h.length_m = 10.0;
    h.speed_mps = 5.0001;
    expect_range(crane_encode_hoist_setpoint(&tx, &h, &f), "HoistSetpoint.Speed", &f);
    struct { crane_msg_t m; double p; double v; const char *sig; } fb[] = {
        { CRANE_MSG_TROLLEY_FEEDBACK, 100.001, 0.0, "TrolleyFeedback.Position" },
        { CRANE_MSG_TROLLEY_FEEDBACK, 0.0, -8.001, "TrolleyFeedback.Velocity" },
        { CRANE_MSG_SLEW_FEEDBACK, 7.1, 0.0, "SlewFeedback.Angle" },
        { CRANE_MSG_SLEW_FEEDBACK, 0.0, 2.1, "SlewFeedback.Rate" },
        { CRANE_MSG_LUFF_FEEDBACK, -0.6, 0.0, "LuffFeedback.Angle" },
        { CRANE_MSG_LUFF_FEEDBACK, 0.0, NAN, "LuffFeedback.Rate" },
        { CRANE_MSG_HOIST_FEEDBACK, -0.001, 0.0, "HoistFeedback.Length" },
        { CRANE_MSG_HOIST_FEEDBACK, 1.0, 8.5, "HoistFeedback.Speed" },
    };
    for (size_t i = 0U; i < (sizeof(fb) / sizeof(fb[0])); i++) {
        crane_axis_feedback_t a = { fb[i].p, fb[i].v };
        expect_range(crane_encode_axis_feedback(&tx, fb[i].m, &a, &f), fb[i].sig, &f);
    }
    crane_rope_angle_t r = { true, 0.5001, 0.0 };
    expect_range(crane_encode_rope_angle(&tx, &r, &f), "RopeAngle.AngleX", &f);
    r.angle_x_rad = 0.0;
    r.angle_y_rad = -0.5001;
    expect_range(crane_encode_rope_angle(&tx, &r, &f), "RopeAngle.AngleY", &f);
    crane_command_t c = { 4U, false, false, false, 0U, 0U };
    expect_range(crane_encode_command(&tx, &c, &f), "Command.Mode", &f);
    /* no counter was consumed by the failures */
    crane_trolley_setpoint_t ok = { 1.0 };
    assert_int_equal(crane_encode_trolley_setpoint(&tx, &ok, &f), CRANE_CAN_OK);
    assert_int_equal(f.data[1] & 0x0FU, 0U);
    assert_null(tx.bad_signal);
}

static void test_null_args(void **state)
{
    (void)state;
    crane_can_frame_t f;
    crane_trolley_setpoint_t v = { 0.0 };
    crane_axis_feedback_t a = { 0.0, 0.0 };
    assert_int_equal(crane_tx_init(NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_rx_init(NULL, NULL), CRANE_CAN_ERR_NULL);
    const crane_e2e_config_t bad = { 0U, 1U };
    assert_int_equal(crane_rx_init(&rx, &bad), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_encode_trolley_setpoint(NULL, &v, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_trolley_setpoint(&tx, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_trolley_setpoint(&tx, &v, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_SYNC, &a, &f), CRANE_CAN_ERR_WRONG_MESSAGE);
    assert_int_equal(crane_encode_drive_status(&tx, CRANE_MSG_SYNC, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_sync(1U, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_CTRL, 0U, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_emcy(CRANE_MSG_EMCY_CTRL, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_trolley_setpoint(&tx, &v, &f), CRANE_CAN_OK);
    assert_int_equal(crane_decode_trolley_setpoint(NULL, &f, &v), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_trolley_setpoint(&rx, NULL, &v), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_trolley_setpoint(&rx, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_any(&rx, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_rx_no_new_data(NULL, CRANE_MSG_COMMAND), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_rx_no_new_data(&rx, CRANE_MSG_SYNC), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_rx_no_new_data(&rx, CRANE_MSG_COUNT), CRANE_CAN_ERR_ARG);
    assert_string_equal(crane_can_strerror(CRANE_CAN_ERR_DLC), "CRANE_CAN_ERR_DLC");
    assert_string_equal(crane_can_strerror(-999), "unknown");
    /* nothing was counted for argument errors */
    assert_int_equal(rx.counters.accepted + rx.counters.wrong_dlc + rx.counters.unknown_id, 0U);
}

/* Every rejection: exact reason, counted once, output untouched. */
static void test_bad_frames_rejected_and_counted(void **state)
{
    (void)state;
    crane_axis_feedback_t sentinel = { 1234.0, 5678.0 };
    crane_axis_feedback_t out = sentinel;
    crane_axis_feedback_t v = { 1.5, -0.25 };
    crane_can_frame_t good;
    crane_can_frame_t f;
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_TROLLEY_FEEDBACK, &v, &good), CRANE_CAN_OK);

    f = good; f.dlc = 7U;
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_DLC);
    f = good; f.dlc = 0U;
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_DLC);
    assert_int_equal(rx.counters.wrong_dlc, 2U);
    f = good; f.id = 0x123U;
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_UNKNOWN_ID);
    assert_int_equal(rx.counters.unknown_id, 1U);
    f = good; f.extended = true;
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_FORMAT);
    f = good; f.remote = true;
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_FORMAT);
    assert_int_equal(rx.counters.wrong_format, 2U);
    f = good; f.id = 0x202U; /* a setpoint handed to the feedback decoder */
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_WRONG_MESSAGE);
    assert_int_equal(rx.counters.wrong_message, 1U);
    f = good; f.id = 0x183U; /* same bytes under the slew identifier: data ID differs */
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_E2E_CRC);
    f = good; f.data[4] ^= 0x01U;
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_E2E_CRC);
    assert_int_equal(rx.counters.wrong_crc, 2U);
    assert_int_equal(rx.last_e2e, CRANE_E2E_WRONG_CRC);
    assert_memory_equal(&out, &sentinel, sizeof(out));

    assert_int_equal(crane_decode_axis_feedback(&rx, &good, NULL, &out), CRANE_CAN_OK);
    assert_true(fabs(out.position - 1.5) < 1e-9);
    out = sentinel;
    assert_int_equal(crane_decode_axis_feedback(&rx, &good, NULL, &out), CRANE_CAN_ERR_E2E_REPEATED);
    assert_int_equal(rx.counters.repeated, 1U);
    /* skip three frames: delta 4 > default max_delta 2 */
    for (int i = 0; i < 4; i++) {
        assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_TROLLEY_FEEDBACK, &v, &f), CRANE_CAN_OK);
    }
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_E2E_SEQUENCE);
    assert_int_equal(rx.counters.wrong_sequence, 1U);
    assert_memory_equal(&out, &sentinel, sizeof(out));
    /* one lost frame is tolerated (max_delta 2) and counted as lost */
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_TROLLEY_FEEDBACK, &v, &f), CRANE_CAN_OK);
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_TROLLEY_FEEDBACK, &v, &f), CRANE_CAN_OK);
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_OK);
    assert_int_equal(rx.counters.lost, 1U);
    assert_int_equal(rx.counters.accepted, 2U);
    assert_int_equal(crane_rx_no_new_data(&rx, CRANE_MSG_TROLLEY_FEEDBACK), CRANE_CAN_OK);
    assert_int_equal(rx.counters.no_new_data, 1U);
}

/* A raw value outside the DBC range inside an otherwise perfect frame (valid
 * CRC and counter) is rejected and names the signal. */
static void test_raw_out_of_range(void **state)
{
    (void)state;
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = 0x202U;
    f.dlc = 8U;
    const int32_t raw = 2000001; /* 200000.1 N */
    f.data[2] = (uint8_t)(raw & 0xFF);
    f.data[3] = (uint8_t)((raw >> 8) & 0xFF);
    f.data[4] = (uint8_t)((raw >> 16) & 0xFF);
    f.data[5] = (uint8_t)((raw >> 24) & 0xFF);
    crane_e2e_tx_state_t e = { 0U };
    assert_int_equal(crane_e2e_protect(&e, CRANE_E2E_DATA_ID_TROLLEY_SETPOINT, f.data, 8U), CRANE_CAN_OK);
    crane_trolley_setpoint_t out = { 7.0 };
    assert_int_equal(crane_decode_trolley_setpoint(&rx, &f, &out), CRANE_CAN_ERR_RANGE);
    assert_string_equal(rx.bad_signal, "TrolleySetpoint.Force");
    assert_true(out.force_n == 7.0);
    assert_int_equal(rx.counters.out_of_range, 1U);

    /* HoistSetpoint.Mode = 3 (4-bit field, DBC range 0..2) */
    (void)memset(&f, 0, sizeof(f));
    f.id = 0x205U;
    f.dlc = 8U;
    f.data[1] = 0x30U;
    e.counter = 0U;
    assert_int_equal(crane_e2e_protect(&e, CRANE_E2E_DATA_ID_HOIST_SETPOINT, f.data, 8U), CRANE_CAN_OK);
    crane_hoist_setpoint_t h;
    assert_int_equal(crane_decode_hoist_setpoint(&rx, &f, &h), CRANE_CAN_ERR_RANGE);
    assert_string_equal(rx.bad_signal, "HoistSetpoint.Mode");
}

static void test_decode_any(void **state)
{
    (void)state;
    crane_can_frame_t f;
    crane_decoded_t d;
    crane_rope_angle_t r = { true, 0.001234, -0.0004321 };
    assert_int_equal(crane_encode_rope_angle(&tx, &r, &f), CRANE_CAN_OK);
    assert_int_equal(crane_decode_any(&rx, &f, &d), CRANE_CAN_OK);
    assert_int_equal(d.msg, CRANE_MSG_ROPE_ANGLE);
    assert_true(fabs(d.rope_angle.angle_x_rad - 0.001234) < 1e-7);
    assert_int_equal(crane_encode_sync(3U, &f), CRANE_CAN_OK);
    assert_int_equal(crane_decode_any(&rx, &f, &d), CRANE_CAN_OK);
    assert_int_equal(d.sync_counter, 3U);
    f.id = 0x7FFU;
    assert_int_equal(crane_decode_any(&rx, &f, &d), CRANE_CAN_ERR_UNKNOWN_ID);
    f.extended = true;
    assert_int_equal(crane_decode_any(&rx, &f, &d), CRANE_CAN_ERR_FORMAT);
}

/* Writes raw into an Intel (little-endian, @1) bit field, as the DBC lays it out. */
static void put_bits(uint8_t *data, uint32_t start, uint32_t len, int64_t raw)
{
    const uint64_t u = (uint64_t)raw;
    for (uint32_t i = 0U; i < len; i++) {
        const uint32_t bit = start + i;
        const uint8_t m = (uint8_t)(1U << (bit % 8U));
        if (((u >> i) & 1U) != 0U) {
            data[bit / 8U] |= m;
        } else {
            data[bit / 8U] &= (uint8_t)~m;
        }
    }
}

/* A frame of msg that is perfect (DLC, counter, CRC) except for the one raw value. */
static crane_can_frame_t frame_with_raw(crane_msg_t msg, uint32_t start, uint32_t len, int64_t raw)
{
    const crane_msg_info_t *info = crane_catalogue_info(msg);
    assert_non_null(info);
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = info->id;
    f.dlc = info->dlc;
    put_bits(f.data, start, len, raw);
    if (info->e2e) {
        crane_e2e_tx_state_t e = { 0U };
        assert_int_equal(crane_e2e_protect(&e, info->data_id, f.data, f.dlc), CRANE_CAN_OK);
    }
    return f;
}

/* Every range-checked signal of every decoder, at its raw limit (accepted) and one step beyond
 * (rejected, the signal named, counted once, the output untouched). Layout and range restated
 * from can/crane.dbc: raw limit = physical limit / scale. */
static void test_each_signal_raw_limit(void **state)
{
    (void)state;
    static const struct {
        crane_msg_t msg;
        uint32_t start;
        uint32_t len;
        int64_t limit;     /* the last raw value inside the DBC range */
        int64_t beyond;    /* the first one outside */
        const char *signal;
    } cases[] = {
        { CRANE_MSG_COMMAND, 12U, 4U, 3, 4, "Command.Mode" },
        { CRANE_MSG_TROLLEY_SETPOINT, 16U, 32U, -2000000, -2000001, "TrolleySetpoint.Force" },
        { CRANE_MSG_SLEW_SETPOINT, 16U, 32U, 20000000, 20000001, "SlewSetpoint.Torque" },
        { CRANE_MSG_LUFF_SETPOINT, 16U, 32U, -20000000, -20000001, "LuffSetpoint.Torque" },
        { CRANE_MSG_HOIST_SETPOINT, 12U, 4U, 2, 3, "HoistSetpoint.Mode" },
        { CRANE_MSG_HOIST_SETPOINT, 16U, 24U, 6000000, 6000001, "HoistSetpoint.Length" },
        { CRANE_MSG_HOIST_SETPOINT, 40U, 24U, -500000, -500001, "HoistSetpoint.Speed" },
        { CRANE_MSG_TROLLEY_FEEDBACK, 12U, 28U, 100000000, 100000001, "TrolleyFeedback.Position" },
        { CRANE_MSG_TROLLEY_FEEDBACK, 40U, 24U, -8000000, -8000001, "TrolleyFeedback.Velocity" },
        { CRANE_MSG_SLEW_FEEDBACK, 12U, 28U, -70000000, -70000001, "SlewFeedback.Angle" },
        { CRANE_MSG_SLEW_FEEDBACK, 40U, 24U, 2000000, 2000001, "SlewFeedback.Rate" },
        { CRANE_MSG_LUFF_FEEDBACK, 12U, 28U, -5000000, -5000001, "LuffFeedback.Angle" },
        { CRANE_MSG_LUFF_FEEDBACK, 40U, 24U, -2000000, -2000001, "LuffFeedback.Rate" },
        { CRANE_MSG_HOIST_FEEDBACK, 12U, 28U, 60000000, 60000001, "HoistFeedback.Length" },
        { CRANE_MSG_HOIST_FEEDBACK, 40U, 24U, 8000000, 8000001, "HoistFeedback.Speed" },
        { CRANE_MSG_ROPE_ANGLE, 16U, 24U, 5000000, 5000001, "RopeAngle.AngleX" },
        { CRANE_MSG_ROPE_ANGLE, 40U, 24U, -5000000, -5000001, "RopeAngle.AngleY" },
        { CRANE_MSG_SYNC, 0U, 8U, 1, 0, "Sync.SyncCounter" },
        { CRANE_MSG_SYNC, 0U, 8U, 240, 241, "Sync.SyncCounter" },
        { CRANE_MSG_HEARTBEAT_TROLLEY, 0U, 8U, 127, 128, "Heartbeat.NmtState" },
        { CRANE_MSG_HEARTBEAT_ROPE_SENS, 0U, 8U, 127, 128, "Heartbeat.NmtState" },
    };
    for (size_t k = 0U; k < (sizeof(cases) / sizeof(cases[0])); k++) {
        crane_decoded_t d;
        crane_decoded_t before;
        crane_can_frame_t f = frame_with_raw(cases[k].msg, cases[k].start, cases[k].len, cases[k].limit);
        assert_int_equal(crane_rx_init(&rx, NULL), CRANE_CAN_OK);
        if (crane_decode_any(&rx, &f, &d) != CRANE_CAN_OK) {
            fail_msg("%s at its raw limit %lld rejected: %s", cases[k].signal, (long long)cases[k].limit,
                     crane_can_strerror(crane_decode_any(&rx, &f, &d)));
        }
        assert_int_equal(d.msg, cases[k].msg);
        assert_int_equal(rx.counters.accepted, 1U);

        f = frame_with_raw(cases[k].msg, cases[k].start, cases[k].len, cases[k].beyond);
        assert_int_equal(crane_rx_init(&rx, NULL), CRANE_CAN_OK);
        (void)memset(&d, 0xA5, sizeof(d));
        before = d;
        before.msg = cases[k].msg;
        assert_int_equal(crane_decode_any(&rx, &f, &d), CRANE_CAN_ERR_RANGE);
        assert_non_null(rx.bad_signal);
        assert_string_equal(rx.bad_signal, cases[k].signal);
        assert_int_equal(rx.counters.out_of_range, 1U);
        assert_int_equal(rx.counters.accepted, 0U);
        assert_memory_equal(&d, &before, sizeof(d));
    }
}

/* Each decoder on its own: NULL arguments are refused without counting; a frame of its message
 * with a wrong DLC is rejected and counted before any signal is read; with the optional msg out
 * argument the identifier comes back. */
static void test_each_decoder_args_and_dlc(void **state)
{
    (void)state;
    crane_command_t c;
    crane_trolley_setpoint_t ts;
    crane_torque_setpoint_t tq;
    crane_hoist_setpoint_t hs;
    crane_axis_feedback_t af;
    crane_rope_angle_t ra;
    crane_drive_status_t ds;
    crane_emcy_t em;
    uint8_t u8 = 0U;
    crane_msg_t m = CRANE_MSG_COUNT;
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));

    assert_int_equal(crane_decode_command(NULL, &f, &c), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_command(&rx, NULL, &c), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_command(&rx, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_torque_setpoint(NULL, &f, &m, &tq), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_torque_setpoint(&rx, NULL, &m, &tq), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_torque_setpoint(&rx, &f, &m, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_hoist_setpoint(NULL, &f, &hs), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_hoist_setpoint(&rx, NULL, &hs), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_hoist_setpoint(&rx, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_axis_feedback(NULL, &f, &m, &af), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_axis_feedback(&rx, NULL, &m, &af), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_rope_angle(NULL, &f, &ra), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_rope_angle(&rx, NULL, &ra), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_rope_angle(&rx, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_drive_status(NULL, &f, &m, &ds), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_drive_status(&rx, NULL, &m, &ds), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_drive_status(&rx, &f, &m, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_sync(NULL, &f, &u8), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_sync(&rx, NULL, &u8), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_sync(&rx, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_heartbeat(NULL, &f, &m, &u8), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_heartbeat(&rx, NULL, &m, &u8), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_heartbeat(&rx, &f, &m, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_emcy(NULL, &f, &m, &em), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_emcy(&rx, NULL, &m, &em), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_emcy(&rx, &f, &m, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_any(NULL, &f, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_decode_any(&rx, NULL, NULL), CRANE_CAN_ERR_NULL);
    assert_memory_equal(&rx.counters, &(crane_rx_counters_t){ 0U }, sizeof(rx.counters));

    /* one wrong-DLC frame per decoder; each is counted exactly once */
    static const crane_msg_t msgs[] = { CRANE_MSG_COMMAND, CRANE_MSG_TROLLEY_SETPOINT, CRANE_MSG_LUFF_SETPOINT,
                                        CRANE_MSG_HOIST_SETPOINT, CRANE_MSG_HOIST_FEEDBACK, CRANE_MSG_ROPE_ANGLE,
                                        CRANE_MSG_SLEW_STATUS, CRANE_MSG_SYNC, CRANE_MSG_HEARTBEAT_HOIST,
                                        CRANE_MSG_EMCY_LUFF };
    uint32_t want = 0U;
    for (size_t k = 0U; k < (sizeof(msgs) / sizeof(msgs[0])); k++) {
        const crane_msg_info_t *info = crane_catalogue_info(msgs[k]);
        assert_non_null(info);
        f.id = info->id;
        f.dlc = (uint8_t)((info->dlc == 8U) ? 7U : 2U);
        int32_t rc;
        switch (msgs[k]) {
        case CRANE_MSG_COMMAND: rc = crane_decode_command(&rx, &f, &c); break;
        case CRANE_MSG_TROLLEY_SETPOINT: rc = crane_decode_trolley_setpoint(&rx, &f, &ts); break;
        case CRANE_MSG_LUFF_SETPOINT: rc = crane_decode_torque_setpoint(&rx, &f, &m, &tq); break;
        case CRANE_MSG_HOIST_SETPOINT: rc = crane_decode_hoist_setpoint(&rx, &f, &hs); break;
        case CRANE_MSG_HOIST_FEEDBACK: rc = crane_decode_axis_feedback(&rx, &f, &m, &af); break;
        case CRANE_MSG_ROPE_ANGLE: rc = crane_decode_rope_angle(&rx, &f, &ra); break;
        case CRANE_MSG_SLEW_STATUS: rc = crane_decode_drive_status(&rx, &f, &m, &ds); break;
        case CRANE_MSG_SYNC: rc = crane_decode_sync(&rx, &f, &u8); break;
        case CRANE_MSG_HEARTBEAT_HOIST: rc = crane_decode_heartbeat(&rx, &f, &m, &u8); break;
        default: rc = crane_decode_emcy(&rx, &f, &m, &em); break;
        }
        assert_int_equal(rc, CRANE_CAN_ERR_DLC);
        want++;
        assert_int_equal(rx.counters.wrong_dlc, want);
    }
    assert_int_equal(rx.counters.accepted, 0U);

    /* the optional msg argument names the message of a multi-message decoder */
    crane_torque_setpoint_t t = { 1234.0 };
    assert_int_equal(crane_encode_torque_setpoint(&tx, CRANE_MSG_LUFF_SETPOINT, &t, &f), CRANE_CAN_OK);
    m = CRANE_MSG_COUNT;
    assert_int_equal(crane_decode_torque_setpoint(&rx, &f, &m, &tq), CRANE_CAN_OK);
    assert_int_equal(m, CRANE_MSG_LUFF_SETPOINT);
    assert_true(fabs(tq.torque_nm - 1234.0) <= STEP_TORQUE);
    const crane_emcy_t e = { 0x8130U, 0x11U, 7U, 0x123456U };
    assert_int_equal(crane_encode_emcy(CRANE_MSG_EMCY_SLEW, &e, &f), CRANE_CAN_OK);
    m = CRANE_MSG_COUNT;
    assert_int_equal(crane_decode_emcy(&rx, &f, &m, &em), CRANE_CAN_OK);
    assert_int_equal(m, CRANE_MSG_EMCY_SLEW);
    assert_int_equal(em.detail, 0x123456U);
    assert_int_equal(crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_LUFF, 5U, &f), CRANE_CAN_OK);
    m = CRANE_MSG_COUNT;
    assert_int_equal(crane_decode_heartbeat(&rx, &f, &m, &u8), CRANE_CAN_OK);
    assert_int_equal(m, CRANE_MSG_HEARTBEAT_LUFF);
    assert_int_equal(u8, 5U);
}

/* Each encoder refuses each NULL argument, and a message of another layout, without touching
 * the alive counter: the next good frame still carries counter 0. */
static void test_each_encoder_args(void **state)
{
    (void)state;
    crane_can_frame_t f;
    const crane_command_t c = { CRANE_MODE_AUTOMATIC, true, false, true, 3U, 7U };
    const crane_torque_setpoint_t t = { 10.0 };
    const crane_hoist_setpoint_t h = { CRANE_HOIST_SPEED, 0.0, 0.5 };
    const crane_axis_feedback_t a = { 0.1, 0.0 };
    const crane_rope_angle_t r = { true, 0.0, 0.0 };
    const crane_drive_status_t d = { 0x0237U, 10, 0U };
    const crane_emcy_t e = { 0U, 0U, 0U, 0U };
    assert_int_equal(crane_encode_command(NULL, &c, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_command(&tx, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_command(&tx, &c, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_torque_setpoint(NULL, CRANE_MSG_SLEW_SETPOINT, &t, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_torque_setpoint(&tx, CRANE_MSG_SLEW_SETPOINT, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_torque_setpoint(&tx, CRANE_MSG_SLEW_SETPOINT, &t, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_torque_setpoint(&tx, CRANE_MSG_TROLLEY_SETPOINT, &t, &f),
                     CRANE_CAN_ERR_WRONG_MESSAGE);
    assert_int_equal(crane_encode_hoist_setpoint(NULL, &h, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_hoist_setpoint(&tx, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_hoist_setpoint(&tx, &h, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_axis_feedback(NULL, CRANE_MSG_HOIST_FEEDBACK, &a, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_HOIST_FEEDBACK, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_HOIST_FEEDBACK, &a, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_rope_angle(NULL, &r, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_rope_angle(&tx, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_rope_angle(&tx, &r, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_drive_status(NULL, CRANE_MSG_LUFF_STATUS, &d, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_drive_status(&tx, CRANE_MSG_LUFF_STATUS, &d, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_drive_status(&tx, CRANE_MSG_LUFF_FEEDBACK, &d, &f), CRANE_CAN_ERR_WRONG_MESSAGE);
    assert_int_equal(crane_encode_emcy(CRANE_MSG_EMCY_CTRL, &e, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_encode_emcy(CRANE_MSG_SYNC, &e, &f), CRANE_CAN_ERR_WRONG_MESSAGE);
    assert_int_equal(crane_encode_heartbeat(CRANE_MSG_SYNC, 5U, &f), CRANE_CAN_ERR_WRONG_MESSAGE);
    /* refusals left every alive counter at 0 (counter: low nibble of byte 1) */
    assert_int_equal(crane_encode_command(&tx, &c, &f), CRANE_CAN_OK);
    assert_int_equal(f.data[1] & 0x0FU, 0U);
    assert_int_equal(crane_encode_drive_status(&tx, CRANE_MSG_LUFF_STATUS, &d, &f), CRANE_CAN_OK);
    assert_int_equal(f.data[1] & 0x0FU, 0U);
    assert_int_equal(crane_encode_hoist_setpoint(&tx, &h, &f), CRANE_CAN_OK);
    assert_int_equal(f.data[1] & 0x0FU, 0U);
}

/* A caller-given E2E configuration is used: with max_delta 1 a single lost frame is already a
 * sequence error, which the default (2) tolerates. */
static void test_rx_init_config(void **state)
{
    (void)state;
    const crane_e2e_config_t strict = { 1U, 10U };
    crane_can_frame_t f;
    const crane_axis_feedback_t v = { 1.0, 0.0 };
    assert_int_equal(crane_rx_init(&rx, &strict), CRANE_CAN_OK);
    assert_int_equal(rx.cfg.max_delta, 1U);
    crane_axis_feedback_t out;
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_SLEW_FEEDBACK, &v, &f), CRANE_CAN_OK);
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_OK);
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_SLEW_FEEDBACK, &v, &f), CRANE_CAN_OK);
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_SLEW_FEEDBACK, &v, &f), CRANE_CAN_OK);
    assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &out), CRANE_CAN_ERR_E2E_SEQUENCE);
    const crane_e2e_config_t too_wide = { CRANE_E2E_COUNTER_MODULO, 10U };
    assert_int_equal(crane_rx_init(&rx, &too_wide), CRANE_CAN_ERR_ARG);
}

/* Every status code's name is its identifier; anything else is "unknown". */
static void test_status_names(void **state)
{
    (void)state;
#define NAMED(c) { (c), #c }
    static const struct { int32_t code; const char *name; } codes[] = {
        NAMED(CRANE_CAN_OK), NAMED(CRANE_CAN_ERR_NULL), NAMED(CRANE_CAN_ERR_ARG),
        NAMED(CRANE_CAN_ERR_UNKNOWN_ID), NAMED(CRANE_CAN_ERR_DLC), NAMED(CRANE_CAN_ERR_FORMAT),
        NAMED(CRANE_CAN_ERR_RANGE), NAMED(CRANE_CAN_ERR_E2E_CRC), NAMED(CRANE_CAN_ERR_E2E_REPEATED),
        NAMED(CRANE_CAN_ERR_E2E_SEQUENCE), NAMED(CRANE_CAN_ERR_WRONG_MESSAGE), NAMED(CRANE_CAN_ERR_SYS),
        NAMED(CRANE_CAN_ERR_AGAIN), NAMED(CRANE_CAN_ERR_TX_FULL), NAMED(CRANE_CAN_ERR_BUS_OFF),
        NAMED(CRANE_CAN_ERR_CLOSED), NAMED(CRANE_CAN_ERR_IFNAME),
    };
#undef NAMED
    for (size_t k = 0U; k < (sizeof(codes) / sizeof(codes[0])); k++) {
        assert_string_equal(crane_can_strerror(codes[k].code), codes[k].name);
    }
    assert_string_equal(crane_can_strerror(1), "unknown");
    assert_string_equal(crane_can_strerror(-11), "unknown");
    assert_string_equal(crane_can_strerror(-26), "unknown");
    assert_string_equal(crane_e2e_status_name(CRANE_E2E_OK), "OK");
    assert_string_equal(crane_e2e_status_name(CRANE_E2E_NO_NEW_DATA), "NO_NEW_DATA");
    assert_string_equal(crane_e2e_status_name(CRANE_E2E_WRONG_CRC), "WRONG_CRC");
    assert_string_equal(crane_e2e_status_name(CRANE_E2E_REPEATED), "REPEATED");
    assert_string_equal(crane_e2e_status_name(CRANE_E2E_WRONG_SEQUENCE), "WRONG_SEQUENCE");
    assert_string_equal(crane_e2e_status_name((crane_e2e_status_t)5), "INVALID");
}

/* Freshness: the feedback answering SYNC s carries s mod 15 as its alive counter, through the
 * SYNC wrap 240 -> 1, and passes the Profile 11 check in sequence; the age against the last SYNC
 * sent is 0 for the answer, k for an answer to s - k; other messages keep their own counters. */
static void test_freshness_echo(void **state)
{
    (void)state;
    uint32_t n_fresh = 0U;
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        if (crane_catalogue[i].freshness) {
            n_fresh++;
            assert_true(crane_catalogue[i].e2e); /* the echo is inside the CRC */
        }
    }
    /* the feedback set and RopeLoad, nothing the runtime sends */
    assert_int_equal(n_fresh, 6U);
    assert_true(crane_catalogue[CRANE_MSG_TROLLEY_FEEDBACK].freshness);
    assert_true(crane_catalogue[CRANE_MSG_ROPE_LOAD].freshness);
    assert_false(crane_catalogue[CRANE_MSG_TROLLEY_SETPOINT].freshness);
    assert_false(crane_catalogue[CRANE_MSG_TROLLEY_STATUS].freshness);

    const crane_axis_feedback_t fb = {1.5, -0.25};
    const crane_drive_status_t ds = {0x0237U, 10, 0U};
    crane_can_frame_t f;
    crane_axis_feedback_t back;
    uint8_t age = 99U;
    for (uint32_t k = 0U; k < 300U; k++) {
        const uint8_t sync = (uint8_t)((k % CRANE_SYNC_COUNTER_MAX) + 1U);
        assert_int_equal(crane_tx_answer_sync(&tx, sync), CRANE_CAN_OK);
        assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_TROLLEY_FEEDBACK, &fb, &f), CRANE_CAN_OK);
        assert_int_equal(f.data[1] & 0x0FU, sync % 15U);
        assert_int_equal(crane_decode_axis_feedback(&rx, &f, NULL, &back), CRANE_CAN_OK);
        if (k > 0U) {
            assert_int_equal(rx.last_e2e, CRANE_E2E_OK);
            assert_int_equal(rx.e2e[CRANE_MSG_TROLLEY_FEEDBACK].lost, 0U); /* +1 per SYNC, wrap included */
        }
        assert_int_equal(crane_freshness_age(&f, sync, &age), CRANE_CAN_OK);
        assert_int_equal(age, 0U);
        for (uint8_t later = 1U; later < 15U; later++) {
            const uint8_t s2 = (uint8_t)((((uint32_t)sync - 1U + later) % CRANE_SYNC_COUNTER_MAX) + 1U);
            assert_int_equal(crane_freshness_age(&f, s2, &age), CRANE_CAN_OK);
            assert_int_equal(age, later);
        }
    }
    /* a status frame is not an echo: its counter runs on per frame */
    assert_int_equal(crane_tx_answer_sync(&tx, 7U), CRANE_CAN_OK);
    assert_int_equal(crane_encode_drive_status(&tx, CRANE_MSG_TROLLEY_STATUS, &ds, &f), CRANE_CAN_OK);
    assert_int_equal(f.data[1] & 0x0FU, 0U);
    assert_int_equal(crane_freshness_age(&f, 7U, &age), CRANE_CAN_ERR_ARG);

    /* arguments */
    assert_int_equal(crane_tx_answer_sync(NULL, 1U), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_tx_answer_sync(&tx, 0U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_tx_answer_sync(&tx, 241U), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_encode_axis_feedback(&tx, CRANE_MSG_TROLLEY_FEEDBACK, &fb, &f), CRANE_CAN_OK);
    assert_int_equal(crane_freshness_age(NULL, 1U, &age), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_freshness_age(&f, 1U, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_freshness_age(&f, 0U, &age), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_freshness_age(&f, 241U, &age), CRANE_CAN_ERR_ARG);
    f.data[1] = (uint8_t)(f.data[1] | 0x0FU); /* the invalid counter 15 */
    assert_int_equal(crane_freshness_age(&f, 1U, &age), CRANE_CAN_ERR_ARG);
}

int main(void)
{
    srand(12345U);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_catalogue_follows_canopen, setup),
        cmocka_unit_test_setup(test_roundtrip_trolley_setpoint, setup),
        cmocka_unit_test_setup(test_roundtrip_all, setup),
        cmocka_unit_test_setup(test_unprotected_messages, setup),
        cmocka_unit_test_setup(test_encode_range_errors, setup),
        cmocka_unit_test_setup(test_null_args, setup),
        cmocka_unit_test_setup(test_bad_frames_rejected_and_counted, setup),
        cmocka_unit_test_setup(test_raw_out_of_range, setup),
        cmocka_unit_test_setup(test_decode_any, setup),
        cmocka_unit_test_setup(test_each_signal_raw_limit, setup),
        cmocka_unit_test_setup(test_each_decoder_args_and_dlc, setup),
        cmocka_unit_test_setup(test_each_encoder_args, setup),
        cmocka_unit_test_setup(test_rx_init_config, setup),
        cmocka_unit_test_setup(test_status_names, setup),
        cmocka_unit_test_setup(test_freshness_echo, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
