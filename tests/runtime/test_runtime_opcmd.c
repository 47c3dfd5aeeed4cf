/*
 * cmocka tests of the operator command on CAN (OperatorCommand 0x187, node 7) through the runtime's
 * CAN mapping and scan cycle: a valid frame becomes the program's command exactly once per counter
 * value; a corrupted CRC, the invalid counter 15, an unknown Kind, a start point or end point outside
 * the DBC range are rejected with their reason and counted, never executed; with operator_commands
 * off the frame is ignored; the scan's merge rule: a stop wins over a start of another source.
 *
 * The frames are packed here bit by bit from the DBC's layout (not with the codec under test), and
 * the packing is checked against the codec's encoder once, so a layout drift fails here.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/can_port_mem.h"
#include "cranecan/e2e.h"
#include "craneruntime/canmap.h"
#include "craneruntime/config.h"
#include "craneruntime/program.h"
#include "craneruntime/scan_cycle.h"

static crane_can_port_t port;
static crane_canmap_t map;
static crane_program_inputs_t in;

/* OperatorCommand of can/crane.dbc: Kind 12|4, StartX 16|22 signed, EndPoint 38|2, StartZ 40|24
 * signed (1 mm), counter 8|4, CRC byte 0 over the data ID and bytes 1..7. */
static crane_can_frame_t pack(uint32_t counter, uint32_t kind, uint32_t end_point, int64_t x_mm, int64_t z_mm)
{
    const uint64_t m22 = (1ULL << 22U) - 1ULL;
    const uint64_t m24 = (1ULL << 24U) - 1ULL;
    const uint64_t bits = ((uint64_t)(counter & 0xFU) << 8U) | ((uint64_t)(kind & 0xFU) << 12U) |
                          (((uint64_t)x_mm & m22) << 16U) | ((uint64_t)(end_point & 0x3U) << 38U) |
                          (((uint64_t)z_mm & m24) << 40U);
    crane_can_frame_t f;
    uint8_t crc = 0U;
    (void)memset(&f, 0, sizeof(f));
    f.id = 0x187U;
    f.dlc = 8U;
    for (uint32_t i = 0U; i < 8U; i++) {
        f.data[i] = (uint8_t)(bits >> (8U * i));
    }
    assert_int_equal(crane_e2e_crc(CRANE_E2E_DATA_ID_OPERATOR_COMMAND, f.data, f.dlc, &crc), CRANE_CAN_OK);
    f.data[0] = crc;
    return f;
}

static void open_map(bool operator_commands)
{
    crane_can_filter_t filters[8];
    uint32_t n = 0U;
    assert_int_equal(crane_canmap_filters(&crane_rt_machine_bridge, filters, 8U, &n), CRANE_RT_OK);
    assert_int_equal(crane_can_port_open_memory(&port, filters, n), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_init(&map, &port, &crane_rt_machine_bridge, 10U), CRANE_RT_OK);
    assert_false(map.operator_commands); /* off until the configuration says on */
    assert_int_equal(crane_canmap_set_operator_commands(&map, operator_commands), CRANE_RT_OK);
}

/* One scan's bus inputs after injecting the frames. */
static void scan(const crane_can_frame_t *frames, uint32_t n)
{
    for (uint32_t i = 0U; i < n; i++) {
        assert_int_equal(crane_can_port_mem_inject(&port, &frames[i], 0U), CRANE_CAN_OK);
    }
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
}

static void test_packing_is_the_codecs(void **state)
{
    (void)state;
    crane_tx_t tx;
    crane_can_frame_t f;
    const crane_operator_command_t v = {CRANE_OPERATOR_START, 12.345, 2U, -0.678};
    assert_int_equal(crane_tx_init(&tx), CRANE_CAN_OK);
    assert_int_equal(crane_encode_operator_command(&tx, &v, &f), CRANE_CAN_OK);
    const crane_can_frame_t p = pack(0U, 1U, 2U, 12345, -678);
    assert_int_equal(f.id, p.id);
    assert_int_equal(f.dlc, p.dlc);
    assert_memory_equal(f.data, p.data, 8U);
    /* the encoder refuses what the decoder would reject, naming the signal */
    const crane_operator_command_t far = {CRANE_OPERATOR_START, 1000.5, 0U, 0.0};
    assert_int_equal(crane_encode_operator_command(&tx, &far, &f), CRANE_CAN_ERR_RANGE);
    assert_string_equal(tx.bad_signal, "OperatorCommand.StartX");
}

static void test_once_per_counter_value(void **state)
{
    (void)state;
    open_map(true);
    const crane_can_frame_t start = pack(0U, 1U, 1U, 2500, -17250);
    scan(&start, 1U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_START);
    assert_true(fabs(in.cmd.x0 - 2.5) < 1e-9);
    assert_true(fabs(in.cmd.z0 + 17.25) < 1e-9);
    assert_int_equal(in.cmd.end_point, 1U);
    assert_int_equal(map.op.taken, 1U);
    /* the same frame again, in the next scan and twice in the one after: repeats, no command */
    scan(&start, 1U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_NONE);
    const crane_can_frame_t twice[2] = {start, start};
    scan(twice, 2U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_NONE);
    assert_int_equal(map.op.repeats, 3U);
    assert_int_equal(map.op.taken, 1U);
    assert_int_equal(map.op.rejected, 0U);
    assert_int_equal(map.counters.e2e_errors, 0U); /* a repeat is no error of the bus */
    /* the next counter value is a new command; so is a jump (a command lost in between) */
    const crane_can_frame_t next[2] = {pack(1U, 2U, 0U, 0, 0), pack(9U, 3U, 0U, 0, 0)};
    scan(&next[0], 1U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_RESET);
    scan(&next[1], 1U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_STOP);
    assert_int_equal(map.op.taken, 3U);
    /* a scan's inputs are taken once: nothing left over for the next scan */
    scan(NULL, 0U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_NONE);
    (void)crane_can_port_close(&port);
}

/* Each bad frame: rejected with its reason, counted, no command in the scan. */
static void expect_rejected(const crane_can_frame_t *f, int32_t reason, const char *signal, uint64_t n)
{
    scan(f, 1U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_NONE);
    assert_int_equal(map.op.rejected, n);
    assert_int_equal(map.op.last_reason, reason);
    if (signal == NULL) {
        assert_null(map.op.last_signal);
    } else {
        assert_non_null(map.op.last_signal);
        assert_string_equal(map.op.last_signal, signal);
    }
    assert_int_equal(map.op.taken, 0U);
}

static void test_bad_frames_are_rejected_and_counted(void **state)
{
    (void)state;
    open_map(true);
    crane_can_frame_t f = pack(0U, 1U, 0U, 1000, -5000);
    f.data[0] ^= 0x01U; /* corrupted CRC */
    expect_rejected(&f, CRANE_CAN_ERR_E2E_CRC, NULL, 1U);
    f = pack(15U, 3U, 0U, 0, 0); /* Profile 11's invalid counter, CRC correct */
    expect_rejected(&f, CRANE_CAN_ERR_E2E_CRC, NULL, 2U);
    assert_int_equal(map.op_rx.counters.wrong_crc, 2U);
    assert_int_equal(map.counters.e2e_errors, 2U);
    f = pack(1U, 0U, 0U, 0, 0); /* Kind 0: no command */
    expect_rejected(&f, CRANE_CAN_ERR_RANGE, "OperatorCommand.Kind", 3U);
    f = pack(2U, 5U, 0U, 0, 0); /* Kind 5: unknown */
    expect_rejected(&f, CRANE_CAN_ERR_RANGE, "OperatorCommand.Kind", 4U);
    f = pack(3U, 1U, 0U, 1000001, 0); /* x0 1000.001 m > 1000 m */
    expect_rejected(&f, CRANE_CAN_ERR_RANGE, "OperatorCommand.StartX", 5U);
    f = pack(4U, 1U, 0U, 0, -200001); /* z0 -200.001 m < -200 m */
    expect_rejected(&f, CRANE_CAN_ERR_RANGE, "OperatorCommand.StartZ", 6U);
    f = pack(5U, 1U, 3U, 0, 0); /* end point 3 of 0..2 */
    expect_rejected(&f, CRANE_CAN_ERR_RANGE, "OperatorCommand.EndPoint", 7U);
    f = pack(6U, 1U, 0U, 0, 0);
    f.dlc = 7U;
    expect_rejected(&f, CRANE_CAN_ERR_DLC, NULL, 8U);
    assert_int_equal(map.op_rx.counters.out_of_range, 5U);
    assert_int_equal(map.counters.rx_rejected, 8U);
    /* the limits themselves are valid: x0 = 1000 m, z0 = -200 m, end point 2 */
    f = pack(7U, 1U, 2U, 1000000, -200000);
    scan(&f, 1U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_START);
    assert_true(fabs(in.cmd.x0 - 1000.0) < 1e-9);
    assert_true(fabs(in.cmd.z0 + 200.0) < 1e-9);
    assert_int_equal(in.cmd.end_point, 2U);
    (void)crane_can_port_close(&port);
}

static void test_off_ignores_the_frame(void **state)
{
    (void)state;
    open_map(false);
    const crane_can_frame_t f = pack(0U, 1U, 0U, 0, 0);
    scan(&f, 1U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_NONE);
    assert_int_equal(map.op.ignored_off, 1U);
    assert_int_equal(map.op.taken, 0U);
    assert_int_equal(map.counters.rx_ignored, 1U);
    assert_int_equal(map.counters.rx_rejected, 0U);
    (void)crane_can_port_close(&port);
}

static void test_merge_rule(void **state)
{
    (void)state;
    crane_operator_cmd_t into;
    crane_operator_cmd_t other;
    (void)memset(&into, 0, sizeof(into));
    (void)memset(&other, 0, sizeof(other));
    assert_false(crane_canmap_merge_command(&into, &other)); /* none + none */
    other.kind = CRANE_CMD_START;
    other.x0 = 1.0;
    assert_false(crane_canmap_merge_command(&into, &other)); /* none + start: the start */
    assert_int_equal(into.kind, CRANE_CMD_START);
    other.kind = CRANE_CMD_RESET;
    assert_true(crane_canmap_merge_command(&into, &other)); /* the earlier source stays */
    assert_int_equal(into.kind, CRANE_CMD_START);
    other.kind = CRANE_CMD_STOP;
    assert_true(crane_canmap_merge_command(&into, &other)); /* a stop wins */
    assert_int_equal(into.kind, CRANE_CMD_STOP);
    other.kind = CRANE_CMD_START;
    assert_true(crane_canmap_merge_command(&into, &other)); /* and stays */
    assert_int_equal(into.kind, CRANE_CMD_STOP);
    assert_false(crane_canmap_merge_command(NULL, &other));
    assert_false(crane_canmap_merge_command(&into, NULL));
    assert_int_equal(crane_canmap_set_operator_commands(NULL, true), CRANE_RT_E_NULL);
    /* two frames in one scan: the stop wins whichever comes first, the other is counted */
    open_map(true);
    const crane_can_frame_t two[2] = {pack(0U, 1U, 0U, 0, 0), pack(1U, 3U, 0U, 0, 0)};
    scan(two, 2U);
    assert_int_equal(in.cmd.kind, CRANE_CMD_STOP);
    assert_int_equal(map.op.superseded, 1U);
    (void)crane_can_port_close(&port);
}

/* The scan cycle: a stop on CAN wins over a start of a host source (LCM, stdin, script) in the
 * same scan, and a stop of the host wins over a start on CAN; the program sees the stop. */
static void scan_with(crane_cmd_kind_t host, uint32_t can_kind, uint32_t counter)
{
    static crane_runtime_config_t cfg;
    static crane_config_errors_t err;
    static crane_program_t program;
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    crane_rt_scan_extra_t extra;
    crane_program_outputs_t out;
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &cfg, &err), CRANE_RT_OK);
    assert_int_equal(crane_program_init(&program, &cfg.program, &diag), CRANE_RT_OK);
    (void)memset(&extra, 0, sizeof(extra));
    extra.cmd.kind = host;
    extra.cmd.x0 = 0.0;
    extra.cmd.z0 = 0.0;
    const crane_can_frame_t f = pack(counter, can_kind, 0U, 0, 0);
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 0U), CRANE_CAN_OK);
    (void)crane_rt_scan_cycle(&map, &program, &extra, &in, &out);
    assert_int_equal(in.cmd.kind, CRANE_CMD_STOP);
    assert_int_equal(program.cause, CRANE_CAUSE_OPERATOR_STOP);
}

static void test_stop_wins_in_the_scan(void **state)
{
    (void)state;
    open_map(true);
    scan_with(CRANE_CMD_START, 3U, 0U); /* CAN stop, host start */
    assert_int_equal(map.op.superseded, 1U);
    scan_with(CRANE_CMD_STOP, 1U, 1U); /* host stop, CAN start */
    assert_int_equal(map.op.superseded, 2U);
    assert_int_equal(map.op.taken, 2U);
    (void)crane_can_port_close(&port);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_packing_is_the_codecs),
        cmocka_unit_test(test_once_per_counter_value),
        cmocka_unit_test(test_bad_frames_are_rejected_and_counted),
        cmocka_unit_test(test_off_ignores_the_frame),
        cmocka_unit_test(test_merge_rule),
        cmocka_unit_test(test_stop_wins_in_the_scan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
