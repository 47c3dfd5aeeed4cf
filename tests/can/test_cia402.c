/*
 * cmocka tests of the cia402 profile's PDO codec (cranecan/cia402.h) against the byte layout of
 * docs/CAN.md "Profile cia402" (little endian; written here byte by byte, not with cantools):
 * each drive's RPDO1 under its own identifier, the hoist's RPDO1 / RPDO2, every TPDO of every drive
 * decoded with its own scaling, and every way a frame is refused (length, remote, extended, range).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/catalogue_gen.h"
#include "cranecan/cia402.h"

static crane_can_frame_t frame(uint32_t id, uint8_t dlc, const uint8_t *d)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = id;
    f.dlc = dlc;
    (void)memcpy(f.data, d, dlc);
    return f;
}

static void le32(uint8_t *p, int32_t v)
{
    const uint32_t u = (uint32_t)v;
    p[0] = (uint8_t)u;
    p[1] = (uint8_t)(u >> 8);
    p[2] = (uint8_t)(u >> 16);
    p[3] = (uint8_t)(u >> 24);
}

static void test_encode(void **state)
{
    (void)state;
    const uint32_t nodes[3] = {CRANE_NODE_TROLLEY, CRANE_NODE_SLEW, CRANE_NODE_LUFF};
    crane_can_frame_t f;
    crane_cia402_torque_control_t t = {0x000FU, CRANE_CIA402_MODE_CST, -1234};
    for (uint32_t i = 0U; i < 3U; i++) {
        assert_int_equal(crane_cia402_encode_torque_control(nodes[i], &t, &f), CRANE_CAN_OK);
        assert_int_equal(f.id, 0x200U + nodes[i]);
        assert_int_equal(f.dlc, 5U);
        const uint8_t want[5] = {0x0FU, 0x00U, 10U, 0x2EU, 0xFBU}; /* -1234 = 0xFB2E */
        assert_memory_equal(f.data, want, 5U);
    }
    assert_int_equal(crane_cia402_encode_torque_control(CRANE_NODE_HOIST, &t, &f), CRANE_CAN_ERR_ARG);
    assert_int_equal(crane_cia402_encode_torque_control(CRANE_NODE_TROLLEY, NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_cia402_encode_torque_control(CRANE_NODE_TROLLEY, &t, NULL), CRANE_CAN_ERR_NULL);
    crane_cia402_position_control_t p = {0x0007U, CRANE_CIA402_MODE_CSP, 17.5};
    assert_int_equal(crane_cia402_encode_position_control(&p, &f), CRANE_CAN_OK);
    uint8_t hp[7] = {0x07U, 0x00U, 8U, 0U, 0U, 0U, 0U};
    le32(&hp[3], 17500000);
    assert_int_equal(f.id, 0x205U);
    assert_int_equal(f.dlc, 7U);
    assert_memory_equal(f.data, hp, 7U);
    p.target_position = -0.001; /* below the DBC's 0 m */
    assert_int_equal(crane_cia402_encode_position_control(&p, &f), CRANE_CAN_ERR_RANGE);
    p.target_position = NAN;
    assert_int_equal(crane_cia402_encode_position_control(&p, &f), CRANE_CAN_ERR_RANGE);
    assert_int_equal(crane_cia402_encode_position_control(NULL, &f), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_cia402_encode_position_control(&p, NULL), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_cia402_encode_velocity_offset(-0.25, &f), CRANE_CAN_OK);
    uint8_t vo[4];
    le32(vo, -250000);
    assert_int_equal(f.id, 0x305U);
    assert_int_equal(f.dlc, 4U);
    assert_memory_equal(f.data, vo, 4U);
    assert_int_equal(crane_cia402_encode_velocity_offset(5.5, &f), CRANE_CAN_ERR_RANGE);
    assert_int_equal(crane_cia402_encode_velocity_offset(0.0, NULL), CRANE_CAN_ERR_NULL);
}

/* Motion TPDOs: each drive's own unit (trolley / hoist 1 um, jib / lever 1e-7 rad) and range. */
static void test_decode_motion(void **state)
{
    (void)state;
    const uint32_t nodes[4] = {CRANE_NODE_TROLLEY, CRANE_NODE_SLEW, CRANE_NODE_LUFF, CRANE_NODE_HOIST};
    const double unit[4] = {1e-6, 1e-7, 1e-7, 1e-6};
    const int32_t above[4] = {100000001, 70000001, 20000001, 60000001}; /* one step beyond the DBC maximum */
    for (uint32_t i = 0U; i < 4U; i++) {
        uint8_t d[8];
        crane_cia402_rx_t r;
        le32(d, 1234567);
        le32(&d[4], -500000);
        crane_can_frame_t f = frame(0x180U + nodes[i], 8U, d);
        assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_OK);
        assert_int_equal(r.kind, CRANE_CIA402_RX_MOTION);
        assert_int_equal(r.node, nodes[i]);
        assert_true(fabs(r.position - (1234567.0 * unit[i])) < 1e-12);
        assert_true(fabs(r.velocity + 0.5) < 1e-12);
        le32(d, above[i]);
        f = frame(0x180U + nodes[i], 8U, d);
        assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_ERR_RANGE);
        assert_int_equal(r.kind, CRANE_CIA402_RX_MOTION);
        assert_true(r.position == 0.0);
        le32(d, 0);
        le32(&d[4], 8000001); /* 8.000001 m/s or 2.000001... beyond every velocity range */
        f = frame(0x180U + nodes[i], 8U, d);
        assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_ERR_RANGE);
        f = frame(0x180U + nodes[i], 7U, d);
        assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_ERR_DLC);
        assert_int_equal(r.node, nodes[i]);
    }
}

static void test_decode_status_and_refusals(void **state)
{
    (void)state;
    const uint32_t nodes[4] = {CRANE_NODE_TROLLEY, CRANE_NODE_SLEW, CRANE_NODE_LUFF, CRANE_NODE_HOIST};
    const uint8_t d[7] = {0x37U, 0x02U, 10U, 0x2CU, 0x01U, 0x50U, 0x82U};
    for (uint32_t i = 0U; i < 4U; i++) {
        crane_cia402_rx_t r;
        crane_can_frame_t f = frame(0x280U + nodes[i], 7U, d);
        assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_OK);
        assert_int_equal(r.kind, CRANE_CIA402_RX_STATUS);
        assert_int_equal(r.statusword, 0x0237U);
        assert_int_equal(r.mode_display, 10);
        assert_int_equal(r.torque_actual, 300);
        assert_int_equal(r.error_code, 0x8250U);
        f.remote = true;
        assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_ERR_DLC);
        f.remote = false;
        f.extended = true;
        assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_ERR_UNKNOWN_ID);
        assert_int_equal(r.kind, CRANE_CIA402_RX_NONE);
    }
    crane_cia402_rx_t r;
    const uint8_t d8[8] = {0};
    crane_can_frame_t f = frame(0x186U, 8U, d8); /* the rope sensor: not a drive PDO */
    assert_int_equal(crane_cia402_decode(&f, &r), CRANE_CAN_ERR_UNKNOWN_ID);
    assert_int_equal(r.kind, CRANE_CIA402_RX_NONE);
    assert_int_equal(crane_cia402_decode(NULL, &r), CRANE_CAN_ERR_NULL);
    assert_int_equal(crane_cia402_decode(&f, NULL), CRANE_CAN_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_encode),
        cmocka_unit_test(test_decode_motion),
        cmocka_unit_test(test_decode_status_and_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
